//! A mesh small enough to be tested whole against a packet of sixteen rays
//! ([`super::ray_packet16`]): its distinct vertices once, so that each is transformed into a
//! packet's ray space once for all the triangles around it (a quad's two triangles share two
//! of their vertices, a closed box's twelve share eight), and its triangles as indices into
//! them.

use super::triangle4::{Triangle4, LANES};

/// Meshes of at most this many four-triangle packets (48 triangles) are tested whole.
pub const SMALL_MESH_MAX_PACKETS: usize = 12;

/// A small mesh's distinct vertices and its triangles, in the order of its tree's packets.
#[derive(Clone, Debug, Default)]
pub struct SmallMesh {
    /// Distinct vertices (equal bit for bit counts as the same), `[axis][vertex]`.
    pub(super) v: [Vec<f32>; 3],
    /// Per triangle: its three vertices' indices into `v` and its id.
    pub(super) tris: Vec<([u8; 3], u32)>,
}

impl SmallMesh {
    /// The triangles of `packets` in packet order (padding lanes left out); `None` for more
    /// than [`SMALL_MESH_MAX_PACKETS`] packets.
    pub fn new(packets: &[Triangle4]) -> Option<SmallMesh> {
        if packets.len() > SMALL_MESH_MAX_PACKETS {
            return None;
        }
        let mut mesh = SmallMesh::default();
        let mut seen: Vec<[u32; 3]> = Vec::new();
        for p in packets {
            for lane in 0..LANES {
                if p.id[lane] == u32::MAX {
                    continue;
                }
                let corners = [0, 1, 2].map(|k| {
                    let bits = [0, 1, 2].map(|a| p.v[k][a][lane].to_bits());
                    let index = seen.iter().position(|&s| s == bits).unwrap_or_else(|| {
                        seen.push(bits);
                        for (a, &b) in bits.iter().enumerate() {
                            mesh.v[a].push(f32::from_bits(b));
                        }
                        seen.len() - 1
                    });
                    // At most 3 * 4 * SMALL_MESH_MAX_PACKETS = 144 vertices.
                    index as u8
                });
                mesh.tris.push((corners, p.id[lane]));
            }
        }
        Some(mesh)
    }

    /// Number of distinct vertices.
    pub fn vertex_count(&self) -> usize {
        self.v[0].len()
    }

    /// Heap bytes.
    pub fn memory_bytes(&self) -> usize {
        self.v.iter().map(|a| a.capacity() * 4).sum::<usize>()
            + self.tris.capacity() * std::mem::size_of::<([u8; 3], u32)>()
    }
}

/// Most distinct vertices a small mesh can have.
pub const SMALL_MESH_MAX_VERTICES: usize = 3 * LANES * SMALL_MESH_MAX_PACKETS;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    #[test]
    fn shared_vertices_are_stored_once_and_triangles_keep_their_order() {
        let (a, b, c, d) = (Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
        let tris = [([a, b, c], 7), ([a, c, d], 3), ([b, c, -d], 9)];
        let packets = [Triangle4::pack(&tris)];
        let m = SmallMesh::new(&packets).unwrap();
        assert_eq!(m.vertex_count(), 5);
        assert_eq!(m.tris, vec![([0, 1, 2], 7), ([0, 2, 3], 3), ([1, 2, 4], 9)]);
        let at = |i: u8| Vec3::new(m.v[0][i as usize], m.v[1][i as usize], m.v[2][i as usize]);
        for ((idx, _), (p, _)) in m.tris.iter().zip(&tris) {
            assert_eq!(idx.map(at), *p);
        }
        let many = vec![packets[0]; SMALL_MESH_MAX_PACKETS + 1];
        assert!(SmallMesh::new(&many).is_none());
    }
}
