//! Which meshes get MikkTSpace tangents at build time: those a normal map is drawn on.

use super::SceneBuilder;
use crate::geometry::TriangleMesh;
use crate::material::Material;
use crate::scene::object::Shape;
use rayon::prelude::*;

impl SceneBuilder {
    /// Gives every mesh (the loose and moving triangles too) that lacks tangents and is drawn
    /// with a normal-mapped material its MikkTSpace tangents
    /// ([`TriangleMesh::generate_tangents`]), before meshes are moved into world space, which
    /// carries the tangents along. Other meshes stay as they are: the tangents cost 48 bytes
    /// a triangle.
    pub(super) fn generate_normal_map_tangents(&mut self) {
        let normal_mapped = |m: u32| {
            self.materials
                .get(m as usize)
                .is_some_and(|m: &Material| m.maps.normal.is_some())
        };
        // The materials each shared mesh's `u32::MAX` triangles take: its instances'.
        let mut instance_mapped = vec![false; self.meshes.len()];
        for o in &self.objects {
            if let Shape::Mesh { mesh, .. } = o.shape {
                if let Some(flag) = instance_mapped.get_mut(mesh as usize - 1) {
                    *flag |= normal_mapped(o.material);
                }
            }
        }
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
            self.loose.generate_tangents();
        }
        for ((mesh, _), wanted) in self.moving_loose.values_mut().zip(moving) {
            if wanted {
                mesh.generate_tangents();
            }
        }
        self.meshes
            .par_iter_mut()
            .zip(shared)
            .filter(|(_, wanted)| *wanted)
            .for_each(|((mesh, _, _), _)| mesh.generate_tangents());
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
