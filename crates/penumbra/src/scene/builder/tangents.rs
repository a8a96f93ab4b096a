//! Which meshes get MikkTSpace tangents at build time: those a normal map is drawn on.

use super::SceneBuilder;
use crate::geometry::TriangleMesh;
use crate::material::Material;
use crate::scene::object::Shape;
use rayon::prelude::*;

impl SceneBuilder {
    /// Gives every mesh (the loose and moving triangles too) that lacks tangents and is drawn
    /// with a normal-mapped material its MikkTSpace tangents
    /// ([`TriangleMesh::generate_tangents_by_set`]), each triangle's from the texture
    /// coordinate set its normal map reads, before meshes are moved into world space, which
    /// carries the tangents along. Other meshes stay as they are: the tangents cost 48 bytes
    /// a triangle.
    pub(super) fn generate_normal_map_tangents(&mut self) {
        let normal_set = |m: u32| {
            self.materials
                .get(m as usize)
                .and_then(|m: &Material| m.maps.normal)
                .map(|s| s.uv_set)
        };
        let normal_mapped = |m: u32| normal_set(m).is_some();
        // The materials each shared mesh's `u32::MAX` triangles take: its instances' (the
        // first normal-mapped instance's set where instances differ).
        let mut instance_mapped = vec![false; self.meshes.len()];
        let mut instance_set = vec![None; self.meshes.len()];
        for o in &self.objects {
            if let Shape::Mesh { mesh, .. } = o.shape {
                if let Some(flag) = instance_mapped.get_mut(mesh as usize - 1) {
                    *flag |= normal_mapped(o.material);
                    let set = &mut instance_set[mesh as usize - 1];
                    *set = set.or(normal_set(o.material));
                }
            }
        }
        let set_of = |materials: &[u32], instances: Option<u8>, t: usize| {
            match materials.get(t).copied().unwrap_or(u32::MAX) {
                u32::MAX => instances,
                m => normal_set(m),
            }
            .unwrap_or(0)
        };
        let wants = |mesh: &TriangleMesh, materials: &[u32], instances: bool| {
            mesh.tangent_indices.is_empty()
                && materials.iter().any(|&m| match m {
                    u32::MAX => instances,
                    m => normal_mapped(m),
                })
        };
        let loose = wants(&self.loose, &self.loose_material, false);
        let moving: Vec<bool> = self
            .moving_loose
            .values()
            .map(|(mesh, materials)| wants(mesh, materials, false))
            .collect();
        let shared: Vec<bool> = self
            .meshes
            .iter()
            .zip(&instance_mapped)
            .map(|((mesh, materials, _), &instances)| {
                // A mesh without per-triangle materials takes its instances' throughout.
                match materials.is_empty() {
                    true => instances && mesh.tangent_indices.is_empty(),
                    false => wants(mesh, materials, instances),
                }
            })
            .collect();
        if loose {
            let materials = &self.loose_material;
            self.loose
                .generate_tangents_by_set(|t| set_of(materials, None, t));
        }
        for ((mesh, materials), wanted) in self.moving_loose.values_mut().zip(moving) {
            if wanted {
                mesh.generate_tangents_by_set(|t| set_of(materials, None, t));
            }
        }
        self.meshes
            .par_iter_mut()
            .zip(shared)
            .zip(instance_set)
            .filter(|((_, wanted), _)| *wanted)
            .for_each(|(((mesh, materials, _), _), instances)| {
                mesh.generate_tangents_by_set(|t| set_of(materials, instances, t))
            });
    }
}

#[cfg(test)]
mod tests {
    use crate::geometry::TriangleMesh;
    use crate::material::{Material, TextureSlot};
    use crate::math::{Transform, Vec2, Vec3};
    use crate::scene::SceneBuilder;

    /// A unit quad with normals and texture coordinates but no tangents.
    fn quad() -> TriangleMesh {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let idx = vec![[0, 1, 2], [0, 2, 3]];
        let mut m = TriangleMesh::new(p, idx.clone()).unwrap();
        m.normals = vec![Vec3::Z];
        m.normal_indices = vec![[0; 3]; 2];
        m.uvs = vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
        m.uv_indices = idx;
        m
    }

    #[test]
    fn only_normal_mapped_meshes_get_tangents() {
        let mut b = SceneBuilder::new();
        let plain = b.material(Material::default());
        let mut mapped = Material::default();
        mapped.maps.normal = Some(TextureSlot::new(0));
        let mapped = b.material(mapped);
        // Its own triangles' material is normal-mapped.
        let own = b.mesh(quad(), vec![mapped; 2], "own");
        // Triangles without a material take a normal-mapped instance's.
        let by_instance = b.mesh(quad(), vec![u32::MAX; 2], "by instance");
        b.instance(by_instance, &Transform::IDENTITY, mapped)
            .unwrap();
        // Neither its triangles nor its instance are normal-mapped.
        let neither = b.mesh(quad(), vec![plain, u32::MAX], "neither");
        b.instance(neither, &Transform::IDENTITY, plain).unwrap();
        b.generate_normal_map_tangents();
        let has = |i: u32| !b.meshes[i as usize].0.tangent_indices.is_empty();
        assert!(has(own) && has(by_instance));
        assert!(!has(neither));
    }

    #[test]
    fn tangents_come_from_the_set_of_the_normal_map() {
        let mut b = SceneBuilder::new();
        let mut on_set_1 = Material::default();
        on_set_1.maps.normal = Some(TextureSlot::new(0).at_uv_set(1));
        let on_set_1 = b.material(on_set_1);
        // Set 1 turned a quarter: u along +y.
        let mut m = quad();
        m.uvs1 = vec![Vec2::Y, Vec2::ZERO, Vec2::X, Vec2::ONE];
        m.uv1_indices = m.uv_indices.clone();
        let own = b.mesh(m.clone(), vec![on_set_1; 2], "own");
        let by_instance = b.mesh(m, Vec::new(), "by instance");
        b.instance(by_instance, &Transform::IDENTITY, on_set_1)
            .unwrap();
        b.generate_normal_map_tangents();
        for mesh in [own, by_instance] {
            let mesh = &b.meshes[mesh as usize].0;
            for t in 0..2 {
                for c in mesh.tangent_corners(t).expect("tangents") {
                    assert!((c.truncate() - Vec3::Y).length() < 1e-5, "{c}");
                }
            }
        }
    }

    #[test]
    fn loose_and_moving_triangles_get_tangents_where_normal_mapped() {
        let mut b = SceneBuilder::new();
        let mut mapped = Material::default();
        mapped.maps.normal = Some(TextureSlot::new(0));
        let mapped = b.material(mapped);
        let still = quad();
        b.loose = still.clone();
        b.loose_material = vec![mapped; 2];
        b.moving_loose.insert(1, (still.clone(), vec![mapped; 2]));
        b.moving_loose.insert(2, (still, vec![u32::MAX; 2]));
        b.generate_normal_map_tangents();
        assert!(!b.loose.tangent_indices.is_empty());
        assert!(!b.moving_loose[&1].0.tangent_indices.is_empty());
        assert!(b.moving_loose[&2].0.tangent_indices.is_empty());
    }
}
