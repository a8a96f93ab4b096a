//! Triangle meshes and their wide BVH with four-triangle leaf packets.

use super::triangle4::{Triangle4, LANES};
use super::{Hit, Triangle, TriangleRay};
use crate::accel::wide::{AnyLeaf, BuildConfig, ClosestLeaf, WideBvh, IN_FLIGHT};
use crate::math::{Aabb, Ray, Vec3};

/// An indexed triangle mesh. Triangle `i` is `indices[i]`; optional per-corner normals.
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
}

impl TriangleMesh {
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
        let [a, b, c] = *self.normal_indices.get(prim as usize)?;
        if a == u32::MAX {
            return None;
        }
        let n = &self.normals;
        (n[a as usize] * (1.0 - u - v) + n[b as usize] * u + n[c as usize] * v).try_normalize()
    }
}

/// Leaf settings: up to 8 triangles (two packets); SAH costs leaves by packets.
/// How a batch query walks its rays through a mesh's BVH (`penumbra trace --traversal`). The
/// answers are the same whichever is chosen; only the speed differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BatchTraversal {
    /// Coherent rays in packets, incoherent ones interleaved where the tree is larger than
    /// the caches, one by one otherwise (see [`MeshBvh::coherent`]).
    #[default]
    Auto,
    /// One ray after another (what a renderer's single-ray query does).
    Single,
    /// Always interleaved.
    Interleaved,
    /// Closest hits in coherent packets of up to eight rays where their directions allow
    /// (same signs and dominant axis; AVX2), the rest one by one. Any-hit queries go one by
    /// one.
    Packets,
}

impl BatchTraversal {
    /// All modes.
    pub const ALL: [BatchTraversal; 4] = [
        BatchTraversal::Auto,
        BatchTraversal::Single,
        BatchTraversal::Interleaved,
        BatchTraversal::Packets,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BatchTraversal::Auto => "auto",
            BatchTraversal::Single => "single",
            BatchTraversal::Interleaved => "interleaved",
            BatchTraversal::Packets => "packets",
        }
    }

    /// Parses a name.
    pub fn parse(s: &str) -> Option<BatchTraversal> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }
}

/// Trees smaller than this stay in a core's caches (two 2 MiB L2s' worth), so interleaving
/// rays gains nothing there.
const INTERLEAVE_MIN_BYTES: usize = 4 << 20;

/// Neighbouring rays within 2 degrees of each other count as coherent.
const COHERENT_COS: f32 = 0.999_39;

const MESH_BUILD: BuildConfig = BuildConfig {
    max_leaf: 8,
    block: LANES,
    traversal_cost: 1.0,
};

/// A mesh's acceleration structure: the wide BVH and its leaf packets, which hold copies of
/// the vertices so that traversal touches no index or vertex array.
#[derive(Clone, Debug, Default)]
pub struct MeshBvh {
    bvh: WideBvh,
    packets: Vec<Triangle4>,
}

impl MeshBvh {
    /// Builds over all triangles (degenerate ones included: they never report a hit).
    pub fn build(mesh: &TriangleMesh) -> MeshBvh {
        let bounds: Vec<Aabb> = (0..mesh.len() as u32)
            .map(|i| mesh.triangle(i).bounds())
            .collect();
        Self::pack(mesh, |mut emit| {
            WideBvh::build_with(&bounds, MESH_BUILD, &mut emit)
        })
    }

    /// Builds over pre-split triangle references ([`crate::accel::wide::presplit`]).
    pub fn build_high_quality(mesh: &TriangleMesh) -> MeshBvh {
        let refs = crate::accel::wide::presplit(mesh.len() as u32, |i| mesh.triangle(i).p);
        Self::pack(mesh, |mut emit| {
            WideBvh::build_with_refs(refs, MESH_BUILD, &mut emit)
        })
    }

    /// Runs a build whose leaves are packed into triangle packets (each triangle once per leaf).
    fn pack(
        mesh: &TriangleMesh,
        build: impl FnOnce(&mut dyn FnMut(&[crate::accel::wide::PrimRef]) -> (u32, u32)) -> WideBvh,
    ) -> MeshBvh {
        let mut packets = Vec::with_capacity(mesh.len() / 3 + 1);
        let mut ids = Vec::new();
        let bvh = build(&mut |refs| {
            ids.clear();
            ids.extend(refs.iter().map(|r| r.id()));
            // Split triangles may land in one leaf more than once.
            ids.sort_unstable();
            ids.dedup();
            let first = packets.len() as u32;
            for chunk in ids.chunks(LANES) {
                let tris: Vec<([Vec3; 3], u32)> =
                    chunk.iter().map(|&id| (mesh.triangle(id).p, id)).collect();
                packets.push(Triangle4::pack(&tris));
            }
            (first, packets.len() as u32 - first)
        });
        packets.shrink_to_fit();
        let packets = crate::huge_pages::advise_huge_pages(packets);
        MeshBvh { bvh, packets }
    }

    /// Bounds of the mesh.
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// Heap bytes of nodes and packets.
    pub fn memory_bytes(&self) -> usize {
        self.bvh.memory_bytes() + self.packets.capacity() * std::mem::size_of::<Triangle4>()
    }

    /// The leaf state of a query of `ray`.
    #[inline(always)]
    fn packet_leaf(&self, ray: &Ray) -> PacketLeaf<'_> {
        PacketLeaf {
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

    /// Nearest hits of many rays, `out(i, hit)` called once per ray in no particular order;
    /// each hit is exactly that of [`MeshBvh::intersect`]. Interleaving (see
    /// [`MeshBvh::interleaves`]) hides memory latency for incoherent rays through a large tree.
    pub fn intersect_batch(
        &self,
        rays: &[Ray],
        mode: BatchTraversal,
        out: &mut impl FnMut(usize, Option<Hit>),
    ) {
        #[cfg(target_arch = "x86_64")]
        if crate::accel::wide::avx2_enabled()
            && (mode == BatchTraversal::Packets
                || (mode == BatchTraversal::Auto && self.coherent(rays)))
        {
            return self.intersect_packets(rays, out);
        }
        self.intersect_rays(rays, self.interleave(rays, mode), out);
    }

    /// Closest hits in packets: runs of up to eight consecutive rays with the same direction
    /// signs and dominant axis go together, shorter runs (under four) one by one.
    #[cfg(target_arch = "x86_64")]
    fn intersect_packets(&self, rays: &[Ray], out: &mut impl FnMut(usize, Option<Hit>)) {
        use crate::accel::wide::packet::PACKET;
        let key = |r: &Ray| {
            let d = r.dir.to_array();
            let signs = d.map(|x| x.is_sign_negative() as usize);
            signs[0] | signs[1] << 1 | signs[2] << 2 | super::triangle::dominant_axis(d) << 3
        };
        let mut i = 0;
        while i < rays.len() {
            let k = key(&rays[i]);
            let mut end = i + 1;
            while end < rays.len() && end - i < PACKET && key(&rays[end]) == k {
                end += 1;
            }
            let run = &rays[i..end];
            // SAFETY: AVX2 is present (checked by the caller).
            if run.len() < PACKET / 2 || !unsafe { self.trace_packet(run, i, out) } {
                for (j, r) in run.iter().enumerate() {
                    out(i + j, self.intersect(r));
                }
            }
            i = end;
        }
    }

    #[inline]
    fn intersect_rays(
        &self,
        rays: &[Ray],
        interleave: bool,
        out: &mut impl FnMut(usize, Option<Hit>),
    ) {
        self.bvh.closest_leaves_batch(
            rays,
            interleave,
            &mut |i| self.packet_leaf(&rays[i]),
            &mut |i, leaf: &PacketLeaf| out(i, leaf.best),
            &|leaf: &PacketLeaf, first, count| leaf.prefetch(first, count),
        );
    }

    /// Occlusion of many rays, `out(i, blocked)` once per ray in no particular order; the
    /// same answers as [`MeshBvh::occluded`], interleaved as for [`MeshBvh::intersect_batch`].
    pub fn occluded_batch(
        &self,
        rays: &[Ray],
        mode: BatchTraversal,
        out: &mut impl FnMut(usize, bool),
    ) {
        self.occluded_rays(rays, self.interleave(rays, mode), out);
    }

    /// Traces `run` (rays `first..` of the batch) as one packet; false, tracing nothing, when
    /// the rays cannot share one.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn trace_packet(
        &self,
        run: &[Ray],
        first: usize,
        out: &mut impl FnMut(usize, Option<Hit>),
    ) -> bool {
        use crate::accel::wide::packet::{closest_packet, BoxPacket, PACKET};
        use crate::geometry::ray_packet::TrianglePacket;
        let (Some(bp), Some(tp)) = (BoxPacket::new(run), TrianglePacket::new(run)) else {
            return false;
        };
        let mut t_max = [0.0f32; PACKET];
        for (t, r) in t_max.iter_mut().zip(run) {
            *t = r.t_max;
        }
        let mut leaf = RayPacketLeaf {
            packets: &self.packets,
            tp,
            best: [None; PACKET],
        };
        closest_packet(
            &self.bvh.nodes,
            self.bvh.root_word(),
            &bp,
            &mut t_max,
            &mut leaf,
        );
        for (j, h) in leaf.best[..run.len()].iter().enumerate() {
            out(first + j, *h);
        }
        true
    }

    /// Whether a batch of `rays` in `mode` is interleaved.
    fn interleave(&self, rays: &[Ray], mode: BatchTraversal) -> bool {
        match mode {
            BatchTraversal::Auto => self.interleaves(rays),
            BatchTraversal::Single | BatchTraversal::Packets => false,
            BatchTraversal::Interleaved => true,
        }
    }

    #[inline]
    fn occluded_rays(&self, rays: &[Ray], interleave: bool, out: &mut impl FnMut(usize, bool)) {
        self.bvh.any_leaves_batch(
            rays,
            interleave,
            &mut |i| self.packet_leaf(&rays[i]),
            &mut |i, blocked, _: &PacketLeaf| out(i, blocked),
            &|leaf: &PacketLeaf, first, count| leaf.prefetch(first, count),
        );
    }

    /// Whether [`MeshBvh::intersect_batch`] interleaves `rays` in [`BatchTraversal::Auto`]. Interleaving pays where
    /// traversal waits on memory: a tree larger than a core's caches, and rays that do not
    /// share a path through it. Coherent rays (neighbours in the batch nearly parallel and
    /// close together, as a camera's are) find their nodes in cache already, and for them the
    /// bookkeeping of switching rays costs more than it hides (measured in
    /// docs/benchmarks.md: 10k triangles, incoherent: -5 %; 1M, primary: -26 %; 1M,
    /// incoherent: +64 %).
    pub fn interleaves(&self, rays: &[Ray]) -> bool {
        self.memory_bytes() >= INTERLEAVE_MIN_BYTES
            && rays.len() >= 2 * IN_FLIGHT
            && !self.coherent(rays)
    }

    /// Whether most neighbours in `rays` are nearly parallel (within 2 degrees) and close
    /// together (1 % of the mesh's size), as a camera's rays are: a sample of 64 pairs decides.
    pub fn coherent(&self, rays: &[Ray]) -> bool {
        if rays.len() < 2 {
            return false;
        }
        let near = self.bounds().diagonal().length() * 0.01;
        let pairs = (rays.len() - 1).min(64);
        let step = (rays.len() - 1) / pairs;
        let coherent = (0..pairs)
            .filter(|k| {
                let (a, b) = (&rays[k * step], &rays[k * step + 1]);
                let cos = a.dir.dot(b.dir) / (a.dir.length() * b.dir.length());
                cos >= COHERENT_COS && a.origin.distance(b.origin) <= near
            })
            .count();
        2 * coherent > pairs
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

/// The leaf tests of [`MeshBvh`]: a type rather than a closure so that its `visit` is forced
/// inline into the traversal (a closure's inlining is left to LLVM's budget).
struct PacketLeaf<'a> {
    packets: &'a [Triangle4],
    pre: TriangleRay,
    t_min: f32,
    best: Option<Hit>,
}

/// The leaf test of packet traversal: each triangle of a leaf against the packet's rays.
#[cfg(target_arch = "x86_64")]
struct RayPacketLeaf<'a> {
    packets: &'a [Triangle4],
    tp: crate::geometry::ray_packet::TrianglePacket,
    best: [Option<Hit>; crate::accel::wide::packet::PACKET],
}

#[cfg(target_arch = "x86_64")]
impl crate::accel::wide::packet::PacketLeaf for RayPacketLeaf<'_> {
    #[inline(always)]
    unsafe fn visit(&mut self, first: u32, count: u32, active: u32, t_max: &mut [f32; 8]) {
        use std::arch::x86_64::_mm256_loadu_ps;
        for p in &self.packets[first as usize..(first + count) as usize] {
            // In lane order with a strict `<`, as the single-ray test breaks ties.
            for lane in 0..LANES {
                if p.id[lane] == u32::MAX {
                    break; // padding lanes come last
                }
                let (mask, t, u, v) = self.tp.intersect(p, lane, _mm256_loadu_ps(t_max.as_ptr()));
                let mut m = mask & active;
                while m != 0 {
                    let r = m.trailing_zeros() as usize;
                    m &= m - 1;
                    t_max[r] = t[r];
                    self.best[r] = Some(Hit {
                        t: t[r],
                        prim: p.id[lane],
                        u: u[r],
                        v: v[r],
                    });
                }
            }
        }
    }
}

impl PacketLeaf<'_> {
    /// Starts loading the packets `first..first + count` (a hint; no effect off x86-64).
    #[inline(always)]
    fn prefetch(&self, first: u32, count: u32) {
        #[cfg(target_arch = "x86_64")]
        if let Some(ps) = self.packets.get(first as usize..(first + count) as usize) {
            for p in ps {
                let a = p as *const Triangle4 as *const i8;
                // SAFETY: prefetching has no architectural effect; the address is of a live
                // packet (160 bytes: lines at 0, 64 and 128 cover it when 16-byte aligned).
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

impl ClosestLeaf for PacketLeaf<'_> {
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

impl AnyLeaf for PacketLeaf<'_> {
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
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    fn soup(n: usize, rng: &mut Pcg32) -> TriangleMesh {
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

    /// Random rays over `mesh`'s region, some limited in range, some starting late.
    fn random_rays(rng: &mut Pcg32, n: usize) -> Vec<Ray> {
        (0..n)
            .map(|k| {
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 12.0 - 1.0;
                let d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5;
                Ray {
                    t_min: if k % 5 == 0 { 0.5 } else { 0.0 },
                    t_max: if k % 4 == 0 { 2.0 } else { f32::INFINITY },
                    ..Ray::new(o, d)
                }
            })
            .collect()
    }

    #[test]
    fn interleaved_batches_give_each_ray_its_own_hit() {
        let mut rng = Pcg32::new(4, 7);
        for n in [0usize, 1, 33, 5000] {
            let mesh = soup(n, &mut rng);
            let bvh = MeshBvh::build(&mesh);
            // Batch sizes around the number of rays in flight, where lanes start and retire.
            for count in [
                0,
                1,
                IN_FLIGHT - 1,
                IN_FLIGHT,
                IN_FLIGHT + 1,
                3 * IN_FLIGHT + 5,
                2000,
            ] {
                let rays = random_rays(&mut rng, count);
                let mut got = vec![None; count];
                let mut seen = vec![0u32; count];
                bvh.intersect_batch(&rays, BatchTraversal::Interleaved, &mut |i, h| {
                    got[i] = h;
                    seen[i] += 1;
                });
                assert!(seen.iter().all(|&c| c == 1), "every ray answered once");
                for (k, r) in rays.iter().enumerate() {
                    // Bit for bit: the same walk, only interleaved.
                    assert_eq!(got[k], bvh.intersect(r), "n={n} count={count} ray {k}");
                }
                let mut blocked = vec![None; count];
                bvh.occluded_batch(&rays, BatchTraversal::Interleaved, &mut |i, b| {
                    assert!(blocked[i].replace(b).is_none(), "ray {i} answered twice");
                });
                for (k, r) in rays.iter().enumerate() {
                    assert_eq!(
                        blocked[k],
                        Some(bvh.occluded(r)),
                        "n={n} count={count} ray {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn packets_find_each_rays_nearest_hit() {
        let mut rng = Pcg32::new(9, 2);
        for n in [0usize, 1, 33, 5000] {
            let mesh = soup(n, &mut rng);
            let bvh = MeshBvh::build(&mesh);
            // Camera-like bundles (packets form) and random rays (most fall back), with
            // limited ranges and late starts in both.
            let mut rays = random_rays(&mut rng, 600);
            for k in 0..1200 {
                let (x, y) = ((k % 40) as f32 / 40.0, (k / 40) as f32 / 30.0);
                let mut r = Ray::new(Vec3::new(5.0, 5.0, -8.0), Vec3::new(x - 0.5, y - 0.5, 1.0));
                if k % 7 == 0 {
                    r.t_max = 9.0;
                }
                if k % 11 == 0 {
                    r.t_min = 8.5;
                }
                rays.push(r);
            }
            let mut got = vec![None; rays.len()];
            bvh.intersect_batch(&rays, BatchTraversal::Packets, &mut |i, h| got[i] = h);
            for (k, r) in rays.iter().enumerate() {
                let want = bvh.intersect(r);
                if got[k] != want {
                    // Only a tie may differ: another triangle at exactly the same t.
                    let (g, w) = (got[k].expect("a hit"), want.expect("a hit"));
                    assert_eq!(g.t, w.t, "n={n} ray {k}");
                    let pre = TriangleRay::new(r);
                    let t = mesh
                        .triangle(g.prim)
                        .intersect(&pre, r.t_min, f32::INFINITY);
                    assert_eq!(t.map(|h| h.0), Some(w.t), "n={n} ray {k}");
                }
            }
        }
    }

    #[test]
    fn batches_interleave_only_incoherent_rays_through_large_trees() {
        let mut rng = Pcg32::new(6, 1);
        let small = MeshBvh::build(&soup(1000, &mut rng));
        let large = MeshBvh::build(&soup(120_000, &mut rng));
        assert!(large.memory_bytes() >= INTERLEAVE_MIN_BYTES);
        let incoherent = random_rays(&mut rng, 4096);
        // A camera's rays: one origin, neighbours a fraction of a degree apart.
        let camera: Vec<Ray> = (0..4096)
            .map(|k| {
                let (x, y) = ((k % 64) as f32 / 64.0, (k / 64) as f32 / 64.0);
                Ray::new(Vec3::new(5.0, 5.0, -20.0), Vec3::new(x - 0.5, y - 0.5, 1.0))
            })
            .collect();
        assert!(large.interleaves(&incoherent));
        assert!(!large.interleaves(&camera));
        assert!(!small.interleaves(&incoherent));
        assert!(!large.interleaves(&incoherent[..IN_FLIGHT]));
        // Whatever the choice, the batch answers as ray-by-ray queries do.
        for rays in [&incoherent, &camera] {
            let mut got = vec![None; rays.len()];
            large.intersect_batch(rays, BatchTraversal::Auto, &mut |i, h| got[i] = h);
            let mut blocked = vec![false; rays.len()];
            large.occluded_batch(rays, BatchTraversal::Auto, &mut |i, b| blocked[i] = b);
            for (k, r) in rays.iter().enumerate() {
                assert_eq!(got[k], large.intersect(r));
                assert_eq!(blocked[k], large.occluded(r));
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
