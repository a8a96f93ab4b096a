//! MikkTSpace tangents for meshes that have normals and texture coordinates but no tangents.
//!
//! A normal map is baked against some tangent frame; MikkTSpace (Mikkelsen 2008) is the one
//! that baking tools and glTF assume where a file gives none, so a normal-mapped mesh without
//! tangents gets them from it rather than from each triangle's own dp/du, which would put
//! seams at every edge where neighbouring triangles' frames differ.

use super::TriangleMesh;
use crate::math::Vec4;
use bevy_mikktspace::{Geometry, TangentSpace};

impl TriangleMesh {
    /// Fills `tangents` by MikkTSpace from the first texture-coordinate set as penumbra
    /// stores it (v up), so each tangent's w gives the bitangent `w * (n x t)` along +v,
    /// the convention of [`TriangleMesh::tangents`]. Triangles without normals or texture
    /// coordinates, and those MikkTSpace leaves without a frame, keep none (their normal
    /// maps fall back to dp/du). Does nothing where the mesh already has tangents or lacks
    /// normals or texture coordinates.
    pub fn generate_tangents(&mut self) {
        self.generate_tangents_by_set(|_| 0);
    }

    /// [`TriangleMesh::generate_tangents`] with each triangle's tangents built from the
    /// texture-coordinate set `set_of(triangle)` (0 `uvs`, 1 `uvs1`): that of the normal map
    /// drawn on it, since a normal map is baked against its own set's frame. MikkTSpace
    /// runs once per set used, over that set's triangles, so a single-set mesh gets what
    /// one run gives.
    pub fn generate_tangents_by_set(&mut self, set_of: impl Fn(usize) -> u8) {
        if !self.tangent_indices.is_empty() || self.normal_indices.is_empty() {
            return;
        }
        let sets: Vec<u8> = (0..self.len()).map(|t| u8::from(set_of(t) != 0)).collect();
        let mut out = vec![None; self.len() * 3];
        for set in [0u8, 1] {
            let has = match set {
                0 => self.has_uvs(),
                _ => !self.uv1_indices.is_empty(),
            };
            if !has || !sets.contains(&set) {
                continue;
            }
            let mut corners = CornerTangents {
                mesh: &*self,
                set,
                sets: &sets,
                out,
            };
            // The crate's error type has no variants: generation cannot fail.
            let _ = bevy_mikktspace::generate_tangents(&mut corners);
            out = corners.out;
        }
        let mut tangents = Vec::with_capacity(out.len());
        let mut indices = Vec::with_capacity(self.len());
        let mut any = false;
        for corner in out.chunks_exact(3) {
            match (corner[0], corner[1], corner[2]) {
                (Some(a), Some(b), Some(c)) => {
                    let base = tangents.len() as u32;
                    tangents.extend([a, b, c]);
                    indices.push([base, base + 1, base + 2]);
                    any = true;
                }
                _ => indices.push([u32::MAX; 3]),
            }
        }
        if any {
            self.tangents = tangents;
            self.tangent_indices = indices;
        }
    }

    /// Whether triangle `prim` has both normals and texture coordinates of `set` at its
    /// corners.
    fn has_normals_and_uvs(&self, prim: usize, set: u8) -> bool {
        let flagged = |idx: &[[u32; 3]]| idx.get(prim).is_some_and(|c| c[0] != u32::MAX);
        let uvs = match set {
            0 => &self.uv_indices,
            _ => &self.uv1_indices,
        };
        flagged(&self.normal_indices) && flagged(uvs)
    }
}

/// The mesh as MikkTSpace reads it for the triangles whose tangents come from texture
/// coordinate set `set`, with a slot per triangle corner for what it writes.
struct CornerTangents<'a> {
    mesh: &'a TriangleMesh,
    set: u8,
    /// Per triangle, the set its tangents come from.
    sets: &'a [u8],
    out: Vec<Option<Vec4>>,
}

impl Geometry for CornerTangents<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.len()
    }

    fn num_vertices_of_face(&self, face: usize) -> usize {
        // A face of another size is skipped by MikkTSpace: triangles lacking an attribute.
        // So is a triangle of the other set.
        match self.sets[face] == self.set && self.mesh.has_normals_and_uvs(face, self.set) {
            true => 3,
            false => 0,
        }
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        let i = self.mesh.indices[face][vert];
        self.mesh.positions[i as usize].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        let i = self.mesh.normal_indices[face][vert];
        self.mesh.normals[i as usize].to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let (uvs, indices) = match self.set {
            0 => (&self.mesh.uvs, &self.mesh.uv_indices),
            _ => (&self.mesh.uvs1, &self.mesh.uv1_indices),
        };
        uvs[indices[face][vert] as usize].to_array()
    }

    fn set_tangent(&mut self, tangent_space: Option<TangentSpace>, face: usize, vert: usize) {
        self.out[face * 3 + vert] = tangent_space
            .map(|t| Vec4::from_array(t.tangent_encoded()))
            .filter(|t| t.is_finite() && t.truncate().length_squared() > 0.0);
    }
}

#[cfg(test)]
mod tests {
    use crate::geometry::TriangleMesh;
    use crate::math::{Vec2, Vec3};

    /// A unit quad in z = 0 as two triangles, normals +z, with the given uv per corner.
    fn quad(uvs: [Vec2; 4]) -> TriangleMesh {
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let mut m = TriangleMesh::new(p, vec![[0, 1, 2], [0, 2, 3]]).unwrap();
        m.normals = vec![Vec3::Z];
        m.normal_indices = vec![[0; 3]; 2];
        m.uvs = uvs.to_vec();
        m.uv_indices = vec![[0, 1, 2], [0, 2, 3]];
        m
    }

    #[test]
    fn tangents_follow_u_and_the_sign_gives_v() {
        // u along +x, v along +y: tangent +x, bitangent n x t = +y = +v, so w = +1.
        let mut m = quad([
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ]);
        m.generate_tangents();
        for prim in 0..2 {
            for t in m.tangent_corners(prim).expect("tangents generated") {
                assert!((t.truncate() - Vec3::X).length() < 1e-5, "{t}");
                assert_eq!(t.w, 1.0);
            }
        }
        // v mirrored (v along -y): the tangent stays +x, the bitangent must point along -y.
        let mut m = quad([
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ]);
        m.generate_tangents();
        for t in m.tangent_corners(0).unwrap() {
            assert!((t.truncate() - Vec3::X).length() < 1e-5, "{t}");
            assert_eq!(t.w, -1.0);
        }
        // u along +y: tangent +y, and n x t = -x must be +v, which runs along -x here.
        let mut m = quad([
            Vec2::new(0.0, 1.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
        ]);
        m.generate_tangents();
        for t in m.tangent_corners(1).unwrap() {
            assert!((t.truncate() - Vec3::Y).length() < 1e-5, "{t}");
            assert_eq!(t.w, 1.0);
        }
    }

    #[test]
    fn each_triangle_takes_its_tangents_from_the_set_it_names() {
        // Set 0: u along +x. Set 1: u along +y, v along -x (a quarter turn).
        let mut m = quad([Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]);
        m.uvs1 = vec![Vec2::Y, Vec2::ZERO, Vec2::X, Vec2::ONE];
        m.uv1_indices = vec![[0, 1, 2], [0, 2, 3]];
        let mut both = m.clone();
        both.generate_tangents_by_set(|t| t as u8);
        for t in both.tangent_corners(0).unwrap() {
            assert!((t.truncate() - Vec3::X).length() < 1e-5, "set 0: {t}");
            assert_eq!(t.w, 1.0);
        }
        // n x t = z x y = -x is +v of set 1: w = 1.
        for t in both.tangent_corners(1).unwrap() {
            assert!((t.truncate() - Vec3::Y).length() < 1e-5, "set 1: {t}");
            assert_eq!(t.w, 1.0);
        }
        // All on set 0 is what generate_tangents gives, bit for bit.
        let mut first = m.clone();
        first.generate_tangents_by_set(|_| 0);
        m.generate_tangents();
        assert_eq!(first.tangents, m.tangents);
        assert_eq!(first.tangent_indices, m.tangent_indices);
        // A triangle on a set the mesh lacks gets none.
        let mut lacking = quad([Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]);
        lacking.generate_tangents_by_set(|t| t as u8);
        assert!(lacking.tangent_corners(0).is_some());
        assert!(lacking.tangent_corners(1).is_none());
    }

    #[test]
    fn vertex_tangents_are_averaged_across_shared_corners() {
        // A bent strip: two quads meeting at x = 1 with a crease, normals shared at the
        // crease. MikkTSpace gives the shared corners one tangent, unlike per-triangle dp/du.
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(2.0, 0.0, 0.5),
            Vec3::new(2.0, 1.0, 0.5),
        ];
        let idx = vec![[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]];
        let mut m = TriangleMesh::new(p, idx.clone()).unwrap();
        let bent = Vec3::new(-0.25, 0.0, 1.0).normalize();
        m.normals = vec![Vec3::Z, (Vec3::Z + bent).normalize(), bent];
        m.normal_indices = vec![[0, 1, 1], [0, 1, 0], [1, 2, 2], [1, 2, 1]];
        m.uvs = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(0.5, 0.0),
            Vec2::new(0.5, 1.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
        ];
        m.uv_indices = idx;
        m.generate_tangents();
        let left = m.tangent_corners(0).unwrap()[1];
        let right = m.tangent_corners(2).unwrap()[0];
        assert!((left - right).length() < 1e-6, "{left} vs {right}");
        // The shared tangent lies between the two faces' dp/du directions.
        let (a, b) = (Vec3::X, Vec3::new(1.0, 0.0, 0.5).normalize());
        let t = left.truncate();
        assert!(t.dot(a) < 1.0 - 1e-4 && t.dot(b) < 1.0 - 1e-4, "{t}");
        assert!((t.length() - 1.0).abs() < 1e-4);
    }

    #[test]
    fn meshes_with_tangents_or_without_attributes_are_left_alone() {
        let mut m = quad([Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]);
        m.uv_indices[1] = [u32::MAX; 3];
        m.generate_tangents();
        assert!(m.tangent_corners(0).is_some());
        assert!(
            m.tangent_corners(1).is_none(),
            "a triangle without uvs keeps none"
        );
        let given = m.tangents.clone();
        m.generate_tangents();
        assert_eq!(m.tangents, given);
        let mut bare = quad([Vec2::ZERO; 4]);
        bare.normal_indices.clear();
        bare.normals.clear();
        bare.generate_tangents();
        assert!(bare.tangent_indices.is_empty());
    }
}
