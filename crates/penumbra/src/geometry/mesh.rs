//! Triangle meshes and their wide BVH with four-triangle leaf packets.

use super::small_mesh::SmallMesh;
use super::triangle4::{Triangle4, TRIANGLE4_LANES};
use super::{Hit, Triangle, TriangleRay};
use crate::accel::wide::{AnyLeaf, BuildConfig, ClosestLeaf, PrimRef, WideBvh};
use crate::math::{Aabb, Ray, Vec2, Vec3, Vec4};
use rayon::prelude::*;

/// An indexed triangle mesh. Triangle `i` is `indices[i]`; optional per-corner normals and
/// texture coordinates, vertex colours and tangents.
#[derive(Clone, Debug, Default)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Vertex indices per triangle (all in range: checked by [`TriangleMesh::new`]).
    pub indices: Vec<[u32; 3]>,
    /// Normals referenced by `normal_indices`.
    pub normals: Vec<Vec3>,
    /// Empty, or per triangle the normal index of each corner (`[u32::MAX; 3]` for a flat
    /// triangle in a mesh where others have normals).
    pub normal_indices: Vec<[u32; 3]>,
    /// Texture coordinates referenced by `uv_indices`; (0, 0) is an image's bottom left.
    pub uvs: Vec<Vec2>,
    /// Empty, or per triangle the texture-coordinate index of each corner (`[u32::MAX; 3]`
    /// for a triangle without them in a mesh where others have them).
    pub uv_indices: Vec<[u32; 3]>,
    /// A second set of texture coordinates (glTF's `TEXCOORD_1`), referenced by
    /// `uv1_indices`, for textures bound at set 1 ([`crate::material::TextureSlot::uv_set`]);
    /// empty unless a material drawn on the mesh reads it.
    pub uvs1: Vec<Vec2>,
    /// Empty, or per triangle the index in `uvs1` of each corner (`[u32::MAX; 3]` for none).
    pub uv1_indices: Vec<[u32; 3]>,
    /// Linear RGBA vertex colours referenced by `color_indices` (glTF's `COLOR_0`), which
    /// multiply the base colour of materials that read them ([`crate::material::MaterialMaps::vertex_color`]).
    pub colors: Vec<Vec4>,
    /// Empty, or per triangle the colour index of each corner (`[u32::MAX; 3]` for none).
    pub color_indices: Vec<[u32; 3]>,
    /// Tangents referenced by `tangent_indices` (glTF's `TANGENT`): xyz along +u, w the sign
    /// of the bitangent `w * (n x t)`, which points along +v. Normal maps use them; a normal-mapped mesh without them gets
    /// MikkTSpace tangents at build time ([`TriangleMesh::generate_tangents`]).
    pub tangents: Vec<Vec4>,
    /// Empty, or per triangle the tangent index of each corner (`[u32::MAX; 3]` for none).
    pub tangent_indices: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// Heap bytes of the vertex data and indices: positions, normals, both texture-coordinate
    /// sets, colours, tangents and every index array.
    pub fn attribute_bytes(&self) -> usize {
        fn bytes<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        bytes(&self.positions)
            + bytes(&self.normals)
            + bytes(&self.uvs)
            + bytes(&self.uvs1)
            + bytes(&self.colors)
            + bytes(&self.tangents)
            + [
                &self.indices,
                &self.normal_indices,
                &self.uv_indices,
                &self.uv1_indices,
                &self.color_indices,
                &self.tangent_indices,
            ]
            .iter()
            .map(|v| bytes(v))
            .sum::<usize>()
    }

    /// Gives back the capacity of every array beyond its length.
    pub fn shrink_to_fit(&mut self) {
        self.positions.shrink_to_fit();
        self.normals.shrink_to_fit();
        self.uvs.shrink_to_fit();
        self.uvs1.shrink_to_fit();
        self.colors.shrink_to_fit();
        self.tangents.shrink_to_fit();
        for v in [
            &mut self.indices,
            &mut self.normal_indices,
            &mut self.uv_indices,
            &mut self.uv1_indices,
            &mut self.color_indices,
            &mut self.tangent_indices,
        ] {
            v.shrink_to_fit();
        }
    }

    /// A mesh without normals; `None` when an index is out of range.
    pub fn new(positions: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Option<Self> {
        let n = positions.len() as u64;
        indices
            .iter()
            .all(|t| t.iter().all(|&i| (i as u64) < n))
            .then_some(TriangleMesh {
                positions,
                indices,
                normals: Vec::new(),
                normal_indices: Vec::new(),
                ..TriangleMesh::default()
            })
    }

    /// Triangle `i` in the mesh's space.
    #[inline]
    pub fn triangle(&self, i: u32) -> Triangle {
        let [a, b, c] = self.indices[i as usize];
        Triangle {
            p: [
                self.positions[a as usize],
                self.positions[b as usize],
                self.positions[c as usize],
            ],
        }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// True without triangles.
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// Bounds of the referenced vertices.
    pub fn bounds(&self) -> Aabb {
        (0..self.len() as u32).fold(Aabb::EMPTY, |b, i| b.union(&self.triangle(i).bounds()))
    }

    /// Interpolated shading normal at barycentrics (u, v), if the mesh has normals.
    pub fn shading_normal(&self, prim: u32, u: f32, v: f32) -> Option<Vec3> {
        let [a, b, c] = corners(&self.normals, &self.normal_indices, prim)?;
        (a * (1.0 - u - v) + b * u + c * v).try_normalize()
    }

    /// The texture coordinates of triangle `prim`'s corners, if it has them.
    #[inline]
    pub fn uv_corners(&self, prim: u32) -> Option<[Vec2; 3]> {
        corners(&self.uvs, &self.uv_indices, prim)
    }

    /// The texture coordinates of set `set` (0: `uvs`, else `uvs1`) at triangle `prim`'s
    /// corners, if it has them.
    #[inline]
    pub fn uv_set_corners(&self, set: u8, prim: u32) -> Option<[Vec2; 3]> {
        match set {
            0 => corners(&self.uvs, &self.uv_indices, prim),
            _ => corners(&self.uvs1, &self.uv1_indices, prim),
        }
    }

    /// The vertex colours of triangle `prim`'s corners, if it has them.
    #[inline]
    pub fn color_corners(&self, prim: u32) -> Option<[Vec4; 3]> {
        corners(&self.colors, &self.color_indices, prim)
    }

    /// The tangents of triangle `prim`'s corners, if it has them.
    #[inline]
    pub fn tangent_corners(&self, prim: u32) -> Option<[Vec4; 3]> {
        corners(&self.tangents, &self.tangent_indices, prim)
    }

    /// Whether any triangle has texture coordinates.
    #[inline]
    pub fn has_uvs(&self) -> bool {
        !self.uv_indices.is_empty()
    }
}

/// A per-corner attribute of triangle `prim`: `values` at its `indices`, if it has them.
#[inline]
fn corners<T: Copy>(values: &[T], indices: &[[u32; 3]], prim: u32) -> Option<[T; 3]> {
    let [a, b, c] = *indices.get(prim as usize)?;
    if a == u32::MAX {
        return None;
    }
    Some([a, b, c].map(|i| values[i as usize]))
}

/// Leaf settings: up to 8 triangles (two packets); SAH costs leaves by packets.
const MESH_BUILD: BuildConfig = BuildConfig {
    max_leaf: 8,
    block: TRIANGLE4_LANES,
    traversal_cost: 1.0,
};

/// Appends a leaf's triangles to `packets`, four to a packet, each triangle once (split
/// triangles may land in one leaf more than once).
fn emit_packets(mesh: &TriangleMesh, refs: &[PrimRef], packets: &mut Vec<Triangle4>) {
    let mut ids: Vec<u32> = refs.iter().map(|r| r.id()).collect();
    ids.sort_unstable();
    ids.dedup();
    for chunk in ids.chunks(TRIANGLE4_LANES) {
        let mut tris = [([Vec3::ZERO; 3], 0u32); TRIANGLE4_LANES];
        for (slot, &id) in tris.iter_mut().zip(chunk) {
            *slot = (mesh.triangle(id).p, id);
        }
        packets.push(Triangle4::pack(&tris[..chunk.len()]));
    }
}

/// A mesh's acceleration structure: the wide BVH and its leaf packets, which hold copies of
/// the vertices so that traversal touches no index or vertex array.
#[derive(Clone, Debug, Default)]
pub struct MeshBvh {
    pub(super) bvh: WideBvh,
    pub(super) packets: Vec<Triangle4>,
    /// For meshes of a few dozen triangles: the same triangles in groups with boxes, for
    /// batches streamed through them in packets of sixteen rays.
    pub(super) small: Option<SmallMesh>,
}

impl MeshBvh {
    /// Builds over all triangles (degenerate ones included: they never report a hit).
    pub fn build(mesh: &TriangleMesh) -> MeshBvh {
        let bounds: Vec<Aabb> = (0..mesh.len() as u32)
            .into_par_iter()
            .map(|i| mesh.triangle(i).bounds())
            .collect();
        Self::pack(WideBvh::build_with(
            &bounds,
            MESH_BUILD,
            &|refs, packets| emit_packets(mesh, refs, packets),
        ))
    }

    /// Builds over pre-split triangle references ([`crate::accel::wide::presplit()`]).
    pub fn build_high_quality(mesh: &TriangleMesh) -> MeshBvh {
        let refs = crate::accel::wide::presplit(mesh.len() as u32, |i| mesh.triangle(i).p);
        Self::pack(WideBvh::build_with_refs(
            refs,
            MESH_BUILD,
            &|refs, packets| emit_packets(mesh, refs, packets),
        ))
    }

    /// The structure from a built tree and its leaves' packets.
    fn pack((bvh, mut packets): (WideBvh, Vec<Triangle4>)) -> MeshBvh {
        packets.shrink_to_fit();
        let packets = crate::huge_pages::advise_huge_pages(packets);
        let small = SmallMesh::new(&packets);
        MeshBvh {
            bvh,
            packets,
            small,
        }
    }

    /// Bounds of the mesh.
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// Heap bytes of nodes and packets.
    pub fn memory_bytes(&self) -> usize {
        self.bvh.memory_bytes()
            + self.packets.capacity() * std::mem::size_of::<Triangle4>()
            + self.small.as_ref().map_or(0, SmallMesh::memory_bytes)
    }

    /// The leaf state of a query of `ray`.
    #[inline(always)]
    pub(super) fn packet_leaf(&self, ray: &Ray) -> MeshLeaf<'_> {
        MeshLeaf {
            packets: &self.packets,
            pre: TriangleRay::new(ray),
            t_min: ray.t_min,
            best: None,
        }
    }

    /// Nearest hit: `prim` is the triangle's index in the mesh.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut leaf = self.packet_leaf(ray);
        self.bvh.closest_leaves(ray, &mut leaf);
        leaf.best
    }

    /// True when anything blocks the ray within its range.
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.occluder(ray).is_some()
    }

    /// Some triangle that blocks the ray within its range (the first found, not the nearest).
    #[inline]
    pub fn occluder(&self, ray: &Ray) -> Option<u32> {
        let mut leaf = self.packet_leaf(ray);
        self.bvh.any_leaves(ray, &mut leaf);
        leaf.best.map(|h| h.prim)
    }
}

/// The single-ray leaf tests of [`MeshBvh`]: a type rather than a closure so that its `visit`
/// is forced inline into the traversal (a closure's inlining is left to LLVM's budget).
pub(super) struct MeshLeaf<'a> {
    packets: &'a [Triangle4],
    pre: TriangleRay,
    t_min: f32,
    /// The nearest hit so far (any hit: the one found).
    pub(super) best: Option<Hit>,
}

impl MeshLeaf<'_> {
    /// Starts loading the packets `first..first + count` (a hint; no effect off x86-64).
    #[inline(always)]
    pub(super) fn prefetch(&self, first: u32, count: u32) {
        #[cfg(target_arch = "x86_64")]
        if let Some(ps) = self.packets.get(first as usize..(first + count) as usize) {
            for p in ps {
                let a = p as *const Triangle4 as *const i8;
                // SAFETY: prefetching has no architectural effect; the address is of a live
                // packet (160 bytes, 16-byte aligned: up to four lines, its first and last
                // bytes and the two lines between).
                unsafe {
                    use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
                    _mm_prefetch::<_MM_HINT_T0>(a);
                    _mm_prefetch::<_MM_HINT_T0>(a.add(64));
                    _mm_prefetch::<_MM_HINT_T0>(a.add(128));
                    _mm_prefetch::<_MM_HINT_T0>(a.add(159));
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (first, count);
    }
}

impl ClosestLeaf for MeshLeaf<'_> {
    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, t_max: &mut f32) {
        for p in &self.packets[first as usize..(first + count) as usize] {
            if let Some((lane, t, u, v)) = p.intersect(&self.pre, self.t_min, *t_max) {
                *t_max = t;
                self.best = Some(Hit {
                    t,
                    prim: p.id[lane],
                    u,
                    v,
                });
            }
        }
    }
}

impl AnyLeaf for MeshLeaf<'_> {
    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, t_max: f32) -> bool {
        for p in &self.packets[first as usize..(first + count) as usize] {
            if let Some((lane, t, u, v)) = p.intersect(&self.pre, self.t_min, t_max) {
                self.best = Some(Hit {
                    t,
                    prim: p.id[lane],
                    u,
                    v,
                });
                return true;
            }
        }
        false
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    pub(in crate::geometry) fn soup(n: usize, rng: &mut Pcg32) -> TriangleMesh {
        let mut positions = Vec::new();
        let mut indices = Vec::new();
        for i in 0..n as u32 {
            let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
            for _ in 0..3 {
                positions.push(c + Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5);
            }
            indices.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        TriangleMesh::new(positions, indices).unwrap()
    }

    #[test]
    fn attribute_bytes_count_every_array() {
        let mut mesh = TriangleMesh::new(vec![Vec3::ZERO; 4], vec![[0, 1, 2], [0, 2, 3]]).unwrap();
        mesh.shrink_to_fit();
        assert_eq!(mesh.attribute_bytes(), 4 * 12 + 2 * 12);
        mesh.normals = vec![Vec3::Y; 4];
        mesh.normal_indices = vec![[0, 1, 2]; 2];
        mesh.uvs = vec![Vec2::ZERO; 4];
        mesh.uv_indices = vec![[0, 1, 2]; 2];
        mesh.uvs1 = vec![Vec2::ZERO; 3];
        mesh.uv1_indices = vec![[0, 1, 2]; 2];
        mesh.colors = vec![Vec4::ONE; 2];
        mesh.color_indices = vec![[0, 1, 0]; 2];
        mesh.tangents = vec![Vec4::ONE; 1];
        mesh.tangent_indices = vec![[0, 0, 0]; 2];
        let vertices = 4 * 12 + 4 * 12 + 4 * 8 + 3 * 8 + 2 * 16 + 16;
        assert_eq!(mesh.attribute_bytes(), vertices + 6 * (2 * 12));
    }

    #[test]
    fn matches_brute_force_exactly() {
        let mut rng = Pcg32::new(2, 3);
        for n in [1usize, 4, 5, 33, 5000] {
            let mesh = soup(n, &mut rng);
            let bvh = MeshBvh::build(&mesh);
            for k in 0..2000 {
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 12.0 - 1.0;
                let mut d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5;
                if k % 9 == 0 {
                    d.x = 0.0;
                }
                let ray = Ray {
                    t_max: if k % 4 == 0 { 2.0 } else { f32::INFINITY },
                    ..Ray::new(o, d)
                };
                let pre = TriangleRay::new(&ray);
                let mut want: Option<(f32, u32)> = None;
                for i in 0..n as u32 {
                    if let Some((t, _, _)) = mesh.triangle(i).intersect(&pre, ray.t_min, ray.t_max)
                    {
                        if want.is_none_or(|w| t < w.0) {
                            want = Some((t, i));
                        }
                    }
                }
                let got = bvh.intersect(&ray);
                assert_eq!(got.map(|h| h.t), want.map(|w| w.0), "n={n} ray {k}");
                if let (Some(g), Some(w)) = (got, want) {
                    let tie = mesh
                        .triangle(g.prim)
                        .intersect(&pre, ray.t_min, ray.t_max)
                        .map(|h| h.0);
                    assert!(g.prim == w.1 || tie == Some(w.0));
                }
                assert_eq!(bvh.occluded(&ray), want.is_some());
            }
        }
    }

    #[test]
    fn empty_mesh_and_out_of_range_indices() {
        let bvh = MeshBvh::build(&TriangleMesh::default());
        assert!(bvh.intersect(&Ray::new(Vec3::ZERO, Vec3::X)).is_none());
        assert!(TriangleMesh::new(vec![Vec3::ZERO], vec![[0, 0, 1]]).is_none());
    }
}
