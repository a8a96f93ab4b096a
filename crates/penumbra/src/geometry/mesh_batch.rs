//! Batch queries of a [`MeshBvh`]: many rays at once, walked as suits them (see
//! [`BatchTraversal`], chosen by [`fast_paths::mesh_walk`]). A small mesh
//! ([`fast_paths::SMALL_MESH_MAX_PACKETS`]) is streamed through its groups of
//! triangles in packets of sixteen rays with AVX-512, eight with AVX2 (rays sorted by shear
//! axes, [`super::ray_stream`]); in larger meshes coherent rays go in packets of eight
//! (AVX2), incoherent rays through a tree larger than the caches are interleaved to hide
//! memory latency, the rest one by one. Every ray gets
//! the answer it would get alone: interleaving bit for bit; packets visit the triangles in
//! the packet's order, not the ray's, so where two triangles lie within a few ulps of each
//! other along a ray (a shared edge, touching surfaces) either may be reported.

use super::batch_traversal::BatchTraversal;
use super::mesh::{MeshBvh, MeshLeaf};
use super::Hit;
use crate::fast_paths::{self, MeshBatch, MeshWalk as Walk};
use crate::math::Ray;
#[cfg(target_arch = "x86_64")]
use {
    super::ray_packet::{load, TrianglePacket},
    super::ray_stream::RayStreams,
    super::triangle4::{Triangle4, TRIANGLE4_LANES},
    crate::accel::wide::packet::{closest_packet, BoxPacket, PacketLeaf, PACKET},
};

impl MeshBvh {
    /// Nearest hits of many rays, `out(i, hit)` called once per ray in no particular order;
    /// each hit is that of [`MeshBvh::intersect`] (see [`BatchTraversal`] for packets).
    pub fn intersect_batch(
        &self,
        rays: &[Ray],
        mode: BatchTraversal,
        out: &mut impl FnMut(usize, Option<Hit>),
    ) {
        let walk = self.walk(rays, mode);
        #[cfg(target_arch = "x86_64")]
        if walk == Walk::Streams {
            let left = self.trace_streams(rays, false, &mut |i, h| out(i, h));
            for i in left {
                out(i, self.intersect(&rays[i]));
            }
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if walk == Walk::Packets {
            return packet_runs(rays, |first, run| {
                // SAFETY: `walk` chooses packets only where AVX2 is present.
                let done = unsafe { self.trace_packet(run, false) };
                for (j, r) in run.iter().enumerate() {
                    out(
                        first + j,
                        done.map_or_else(|| self.intersect(r), |best| best[j]),
                    );
                }
            });
        }
        self.intersect_rays(rays, walk == Walk::Interleaved, out);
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
            &mut |i, leaf: &MeshLeaf| out(i, leaf.best),
            &|leaf: &MeshLeaf, first, count| leaf.prefetch(first, count),
        );
    }

    /// Occlusion of many rays, `out(i, blocked)` once per ray in no particular order; the
    /// same answers as [`MeshBvh::occluded`], walked as for [`MeshBvh::intersect_batch`].
    pub fn occluded_batch(
        &self,
        rays: &[Ray],
        mode: BatchTraversal,
        out: &mut impl FnMut(usize, bool),
    ) {
        let walk = self.walk(rays, mode);
        #[cfg(target_arch = "x86_64")]
        if walk == Walk::Streams {
            let left = self.trace_streams(rays, true, &mut |i, h| out(i, h.is_some()));
            for i in left {
                out(i, self.occluded(&rays[i]));
            }
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if walk == Walk::Packets {
            return packet_runs(rays, |first, run| {
                // SAFETY: `walk` chooses packets only where AVX2 is present.
                let done = unsafe { self.trace_packet(run, true) };
                for (j, r) in run.iter().enumerate() {
                    out(
                        first + j,
                        done.map_or_else(|| self.occluded(r), |b| b[j].is_some()),
                    );
                }
            });
        }
        self.occluded_rays(rays, walk == Walk::Interleaved, out);
    }

    /// How a batch of `rays` in `mode` is walked ([`fast_paths::mesh_walk`]).
    fn walk(&self, rays: &[Ray], mode: BatchTraversal) -> Walk {
        let batch = MeshBatch {
            level: crate::simd::level(),
            stream_groups: self.small.as_ref().map_or(0, |m| m.groups.len()),
            rays: rays.len(),
            tree_bytes: self.memory_bytes(),
        };
        fast_paths::mesh_walk(mode, batch, || self.coherent(rays))
    }

    crate::simd::avx2_fn! {
        /// Traces `run` as one packet: each ray's nearest hit, or with `any` some hit; `None`,
        /// tracing nothing, for runs too short to pay or whose rays cannot share a packet.
        ///
        /// # Safety
        /// The CPU must support AVX2.
        unsafe fn trace_packet(&self, run: &[Ray], any: bool) -> Option<[Option<Hit>; PACKET]> {
            if run.len() < fast_paths::PACKET_MIN_RUN {
                return None;
            }
            let (Some(bp), Some(tp)) = (BoxPacket::new(run), TrianglePacket::new(run)) else {
                return None;
            };
            let mut t_max = [0.0f32; PACKET];
            for (t, r) in t_max.iter_mut().zip(run) {
                *t = r.t_max;
            }
            let mut leaf = MeshPacketLeaf {
                packets: &self.packets,
                tp,
                best: [None; PACKET],
                any,
            };
            closest_packet(
                &self.bvh.nodes,
                self.bvh.root_word(),
                &bp,
                &mut t_max,
                &mut leaf,
            );
            Some(leaf.best)
        }
    }

    /// Streams `rays` through the small mesh ([`RayStreams`]): `out(i, hit)` with each ray's
    /// nearest hit (or with `any` some hit); returns the rays left to the caller (shear
    /// classes too small to pay, rays with a zero direction component), traced apart
    /// through the tree so that the answer callback stays small
    /// enough to inline per ray (+7 % on the Mitsuba box).
    ///
    /// AVX2 at least must be present (as `walk` checks).
    #[cfg(target_arch = "x86_64")]
    fn trace_streams(
        &self,
        rays: &[Ray],
        any: bool,
        out: &mut impl FnMut(usize, Option<Hit>),
    ) -> Vec<usize> {
        let mut left = Vec::new();
        // `walk` chooses streams only for small meshes.
        let Some(mesh) = &self.small else {
            return (0..rays.len()).collect();
        };
        thread_local! {
            static STREAMS: std::cell::RefCell<RayStreams> =
                std::cell::RefCell::new(RayStreams::new());
        }
        STREAMS.with_borrow_mut(|streams| streams.trace(rays, mesh, any, out, &mut left));
        left
    }

    #[inline]
    fn occluded_rays(&self, rays: &[Ray], interleave: bool, out: &mut impl FnMut(usize, bool)) {
        self.bvh.any_leaves_batch(
            rays,
            interleave,
            &mut |i| self.packet_leaf(&rays[i]),
            &mut |i, blocked, _: &MeshLeaf| out(i, blocked),
            &|leaf: &MeshLeaf, first, count| leaf.prefetch(first, count),
        );
    }

    /// Whether [`MeshBvh::intersect_batch`] interleaves `rays` in [`BatchTraversal::Auto`]. Interleaving pays where
    /// traversal waits on memory: a tree larger than a core's caches, and rays that do not
    /// share a path through it. Coherent rays (neighbours in the batch nearly parallel and
    /// close together, as a camera's are) find their nodes in cache already, and for them the
    /// bookkeeping of switching rays costs more than it hides (docs/benchmark-log.md has the
    /// measurements).
    pub fn interleaves(&self, rays: &[Ray]) -> bool {
        self.walk(rays, BatchTraversal::Auto) == Walk::Interleaved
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
                cos >= fast_paths::COHERENT_COS && a.origin.distance(b.origin) <= near
            })
            .count();
        2 * coherent > pairs
    }
}

#[cfg(target_arch = "x86_64")]
const _: () = assert!(2 * fast_paths::PACKET_MIN_RUN == PACKET);

/// Calls `run(first, rays)` for each run of up to eight consecutive rays with the same
/// direction signs and dominant axis: the rays that can share a packet.
#[cfg(target_arch = "x86_64")]
fn packet_runs(rays: &[Ray], mut run: impl FnMut(usize, &[Ray])) {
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
        run(i, &rays[i..end]);
        i = end;
    }
}

/// The leaf test of packet traversal: each triangle of a leaf against the packet's rays.
#[cfg(target_arch = "x86_64")]
struct MeshPacketLeaf<'a> {
    packets: &'a [Triangle4],
    tp: TrianglePacket,
    best: [Option<Hit>; PACKET],
    /// Any-hit: a ray's first hit ends its search (its `t_max` drops to -inf, so it enters no
    /// further box); else the nearest so far lowers `t_max`.
    any: bool,
}

#[cfg(target_arch = "x86_64")]
impl PacketLeaf for MeshPacketLeaf<'_> {
    #[inline(always)]
    unsafe fn visit(&mut self, first: u32, count: u32, active: u32, t_max: &mut [f32; PACKET]) {
        for p in &self.packets[first as usize..(first + count) as usize] {
            // In lane order with a strict `<`, as the single-ray test breaks ties.
            for lane in 0..TRIANGLE4_LANES {
                if p.id[lane] == u32::MAX {
                    break; // padding lanes come last
                }
                let (mask, t, u, v) = self.tp.intersect(p, lane, load(t_max));
                let mut m = mask & active;
                while m != 0 {
                    let r = m.trailing_zeros() as usize;
                    m &= m - 1;
                    t_max[r] = if self.any { f32::NEG_INFINITY } else { t[r] };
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

#[cfg(test)]
mod tests {
    use super::super::mesh::tests::soup;
    use super::*;
    use crate::accel::wide::IN_FLIGHT;
    use crate::geometry::{TriangleMesh, TriangleRay};
    use crate::math::Vec3;
    use crate::sampling::Pcg32;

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
    fn packets_find_each_rays_nearest_hit_and_occlusion() {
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
            let mut blocked = vec![None; rays.len()];
            bvh.occluded_batch(&rays, BatchTraversal::Packets, &mut |i, b| {
                assert!(blocked[i].replace(b).is_none(), "ray {i} answered twice");
            });
            for (k, r) in rays.iter().enumerate() {
                assert_eq!(blocked[k], Some(bvh.occluded(r)), "n={n} ray {k}");
            }
            let mut got = vec![None; rays.len()];
            bvh.intersect_batch(&rays, BatchTraversal::Packets, &mut |i, h| got[i] = h);
            assert_single_ray_answers(&mesh, &bvh, &rays, &got, n);
        }
    }

    /// Each of `got` is the single-ray query's hit, or a tie: another triangle at exactly the
    /// same t (in these soups exactly the same; in general within a few ulps).
    fn assert_single_ray_answers(
        mesh: &TriangleMesh,
        bvh: &MeshBvh,
        rays: &[Ray],
        got: &[Option<Hit>],
        n: usize,
    ) {
        for (k, r) in rays.iter().enumerate() {
            let want = bvh.intersect(r);
            if got[k] != want {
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

    #[test]
    fn small_meshes_are_tested_whole_with_single_ray_answers() {
        let mut rng = Pcg32::new(5, 8);
        // Without AVX2 the batch goes another way: the answers are checked all the same, the
        // choice of streams not (and the skip says so).
        let avx2 = crate::test_support::simd_level_runs(crate::simd::Level::Avx2);
        for n in [0usize, 1, 7, 33, 4 * fast_paths::SMALL_MESH_MAX_PACKETS] {
            let mesh = soup(n, &mut rng);
            let bvh = MeshBvh::build(&mesh);
            // Random rays (every shear class, of both signs, mixed in the batch), limited
            // ranges and late starts, and a batch size that leaves partial packets.
            let rays = random_rays(&mut rng, 3001);
            if avx2 {
                // A mesh of one group goes one ray at a time (a random soup of more than
                // four triangles is split and not merged back into one).
                let streamed = bvh.walk(&rays, BatchTraversal::Auto) == Walk::Streams;
                assert_eq!(streamed, n > 4, "n={n}");
            }
            let mut got = vec![None; rays.len()];
            let mut seen = vec![0u32; rays.len()];
            bvh.intersect_batch(&rays, BatchTraversal::Auto, &mut |i, h| {
                got[i] = h;
                seen[i] += 1;
            });
            assert!(seen.iter().all(|&c| c == 1), "every ray answered once");
            assert_single_ray_answers(&mesh, &bvh, &rays, &got, n);
            let mut blocked = vec![None; rays.len()];
            bvh.occluded_batch(&rays, BatchTraversal::Auto, &mut |i, b| {
                assert!(blocked[i].replace(b).is_none(), "ray {i} answered twice");
            });
            for (k, r) in rays.iter().enumerate() {
                assert_eq!(blocked[k], Some(bvh.occluded(r)), "n={n} ray {k}");
            }
        }
        // Larger meshes keep their tree.
        let big = MeshBvh::build(&soup(4 * fast_paths::SMALL_MESH_MAX_PACKETS + 1, &mut rng));
        let rays = random_rays(&mut rng, 64);
        assert_ne!(big.walk(&rays, BatchTraversal::Auto), Walk::Streams);
    }

    #[test]
    fn batches_interleave_only_incoherent_rays_through_large_trees() {
        let mut rng = Pcg32::new(6, 1);
        let small = MeshBvh::build(&soup(1000, &mut rng));
        let large = MeshBvh::build(&soup(120_000, &mut rng));
        assert!(large.memory_bytes() >= fast_paths::INTERLEAVE_MIN_BYTES);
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
}
