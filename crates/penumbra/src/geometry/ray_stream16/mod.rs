//! A batch of rays streamed through a small mesh, sixteen rays to an AVX-512 packet: the
//! watertight test of [`super::Triangle4`] (and of [`super::ray_packet`]), one ray per lane.
//! Every lane does the same operations in the same order on the same values as the
//! single-ray test, so each ray's t, u and v are bit for bit those it would get alone; of
//! several triangles at exactly the same t, the first in the mesh's order is kept.
//!
//! The rays are sorted by shear class (the rays of a packet must share their shear axes),
//! and each class is streamed through the mesh's groups of triangles ([`SmallMesh`]): for
//! each group in turn, every ray of the stream is slab-tested against the group's box
//! (sixteen at a time, against its best hit so far), the rays that enter it are compacted
//! into packets, and only those packets test the group's triangles. Rays inside a room cross
//! one or two of its walls and miss most of its furniture, and a shadow ray reaches none of
//! the walls, so a ray tests a few of a mesh's triangles rather than all of them, while each
//! packet still fills its lanes (a packet of incoherent rays tested in place would enter
//! nearly every box).

use super::small_mesh::{MeshGroup, SmallMesh, GROUP_MAX};
use super::triangle::Axis;
use super::triangle4::redo_zero_edge_lanes;
use super::{Hit, TriangleRay};
use crate::accel::wide::ROBUST_FAR;
use crate::math::Ray;
use std::arch::x86_64::*;
use std::mem::{offset_of, size_of, MaybeUninit};

/// Rays per packet (AVX-512 lanes).
pub const RAYS16: usize = 16;

/// Classes with fewer rays are left to the caller (their packets would be nearly empty).
const MIN_STREAM: usize = RAYS16 / 4;

/// Rays sorted at a time: bounds the scratch arrays and keeps byte offsets in an `i32`.
const BLOCK: usize = 4096;

/// Most vertices in one group of a [`SmallMesh`].
const MAX_GROUP_VERTICES: usize = 3 * GROUP_MAX;

/// The shear axes of `ray`'s watertight test as one of six classes (dominant axis and the
/// sign of that component): rays of a class share a packet. [`classes16`] computes it for
/// sixteen rays at once; this is the reference it is tested against.
#[cfg(test)]
fn shear_class(ray: &Ray) -> u8 {
    let d = ray.dir.to_array();
    let k = super::triangle::dominant_axis(d);
    (2 * k + (d[k] < 0.0) as usize) as u8
}

/// Per-thread scratch for streaming batches of rays: the ray indices of each shear class
/// (each list's count in its last slot) and the stream of one class. Its arrays grow to the
/// largest batch and are reused.
pub struct RayStreams {
    lists: [Vec<i32>; 6],
    stream: RayStream16,
}

/// The rays of one shear class and their best hits so far, structure of arrays, each array
/// padded to whole packets.
struct RayStream16 {
    kx: Axis,
    ky: Axis,
    kz: Axis,
    len: usize,
    /// Origins in shear order.
    o: [Vec<f32>; 3],
    /// The single-ray test's constants: d[kx] / d[kz], d[ky] / d[kz] and 1 / d[kz].
    s: [Vec<f32>; 3],
    /// Inverse direction components along kx and ky for the slab tests, zeros made tiny
    /// as the tree's are (`BoxRay`); along kz it is `s[2]`.
    inv_xy: [Vec<f32>; 2],
    t_min: Vec<f32>,
    /// The best hit so far: t (the ray's `t_max` until it has one), the unscaled
    /// barycentrics of vertices 1 and 2 (divided by `det` at the end), their scale and
    /// the triangle id (-1 for none).
    t: Vec<f32>,
    v: Vec<f32>,
    w: Vec<f32>,
    det: Vec<f32>,
    id: Vec<i32>,
    /// The stream indices of the rays entering a group.
    entering: Vec<i32>,
}

/// Sixteen rays of a stream in registers: a packet.
struct RayPacket16 {
    o: [__m512; 3],
    s: [__m512; 3],
    t_min: __m512,
}

/// The best hits of a packet's lanes.
struct Best16 {
    t: __m512,
    v: __m512,
    w: __m512,
    det: __m512,
    id: __m512i,
}

impl Default for RayStreams {
    fn default() -> Self {
        Self::new()
    }
}

impl RayStreams {
    /// Empty scratch.
    pub fn new() -> RayStreams {
        RayStreams {
            lists: Default::default(),
            stream: RayStream16::new(),
        }
    }

    /// Traces `rays` against every triangle of `mesh`: `out(i, hit)` with each ray's nearest
    /// hit in its `(t_min, t_max)` (or with `any` some hit), except for the rays left to the
    /// caller (those of shear classes too small to pay), whose indices go to `left`.
    ///
    /// # Safety
    /// The CPU must support AVX-512F and POPCNT ([`crate::accel::wide::avx512_enabled`]).
    #[target_feature(enable = "avx512f,popcnt")]
    pub unsafe fn trace(
        &mut self,
        rays: &[Ray],
        mesh: &SmallMesh,
        any: bool,
        out: &mut impl FnMut(usize, Option<Hit>),
        left: &mut Vec<usize>,
    ) {
        for (b, block) in rays.chunks(BLOCK).enumerate() {
            self.sort(block);
            for c in 0..6 {
                let count = self.counts(c);
                let list = &self.lists[c][..count];
                let first = b * BLOCK;
                if list.len() < MIN_STREAM {
                    left.extend(list.iter().map(|&i| first + i as usize));
                    continue;
                }
                self.stream.fill(block, list);
                self.stream.trace(mesh, any);
                for (j, &i) in list.iter().enumerate() {
                    out(first + i as usize, self.stream.hit(j));
                }
            }
        }
    }

    /// The number of rays of class `c` after [`RayStreams::sort`] (kept in the list's
    /// spare last slot).
    fn counts(&self, c: usize) -> usize {
        let list = &self.lists[c];
        list[list.len() - 1] as usize
    }

    /// Sorts `block`'s ray indices into the six class lists, in order: the classes of
    /// sixteen rays at once from their gathered directions, then each class's indices
    /// compacted.
    #[target_feature(enable = "avx512f,popcnt")]
    unsafe fn sort(&mut self, block: &[Ray]) {
        let n = block.len();
        let padded = n.div_ceil(RAYS16) * RAYS16;
        // A slot per ray, a packet to spare for whole-register stores, and the count.
        for list in &mut self.lists {
            if list.len() < padded + RAYS16 + 1 {
                list.resize(padded + RAYS16 + 1, 0);
            }
        }
        let mut counts = [0usize; 6];
        let mut at = iota();
        let base = block.as_ptr() as *const u8;
        for c in (0..n).step_by(RAYS16) {
            let lanes = tail_mask(n - c);
            let offsets = _mm512_mullo_epi32(at, _mm512_set1_epi32(size_of::<Ray>() as i32));
            let dir =
                |axis: usize| gather_field(base, offsets, lanes, offset_of!(Ray, dir) + 4 * axis);
            let class = classes16(dir(0), dir(1), dir(2));
            for (k, list) in self.lists.iter_mut().enumerate() {
                let of_k = _mm512_mask_cmpeq_epi32_mask(lanes, class, _mm512_set1_epi32(k as i32));
                let packed = _mm512_maskz_compress_epi32(of_k, at);
                _mm512_storeu_si512(list.as_mut_ptr().add(counts[k]) as *mut _, packed);
                counts[k] += of_k.count_ones() as usize;
            }
            at = _mm512_add_epi32(at, _mm512_set1_epi32(RAYS16 as i32));
        }
        for (list, count) in self.lists.iter_mut().zip(counts) {
            let last = list.len() - 1;
            list[last] = count as i32;
        }
    }
}

impl RayStream16 {
    /// An empty stream, whose arrays [`RayStream16::fill`] grows and then reuses.
    fn new() -> RayStream16 {
        RayStream16 {
            kx: Axis::X,
            ky: Axis::Y,
            kz: Axis::Z,
            len: 0,
            o: Default::default(),
            s: Default::default(),
            inv_xy: Default::default(),
            t_min: Vec::new(),
            t: Vec::new(),
            v: Vec::new(),
            w: Vec::new(),
            det: Vec::new(),
            id: Vec::new(),
            entering: Vec::new(),
        }
    }

    /// Makes this the stream of `rays[i]` for each `i` of `list` (at least one), rays that
    /// share their shear class.
    #[target_feature(enable = "avx512f,popcnt")]
    unsafe fn fill(&mut self, rays: &[Ray], list: &[i32]) {
        let len = list.len();
        let padded = len.div_ceil(RAYS16) * RAYS16;
        let first = TriangleRay::new(&rays[list[0] as usize]);
        (self.kx, self.ky, self.kz, self.len) = (first.kx, first.ky, first.kz, len);
        let axes = [first.kx.index(), first.ky.index(), first.kz.index()];
        // The arrays only grow; every lane of `0..padded` read later is written here, or
        // (the best hit's) scattered before it is read.
        let grow = |a: &mut Vec<f32>| {
            if a.len() < padded {
                a.resize(padded, 0.0);
            }
        };
        self.o
            .iter_mut()
            .chain(&mut self.s)
            .chain(&mut self.inv_xy)
            .for_each(grow);
        for a in [
            &mut self.t_min,
            &mut self.t,
            &mut self.v,
            &mut self.w,
            &mut self.det,
        ] {
            grow(a);
        }
        self.id.clear();
        self.id.resize(padded, -1);
        if self.entering.len() < padded + RAYS16 {
            self.entering.resize(padded + RAYS16, 0);
        }
        let base = rays.as_ptr() as *const u8;
        let one = _mm512_set1_ps(1.0);
        for c in (0..padded).step_by(RAYS16) {
            let lanes = tail_mask(len - c);
            let idx = _mm512_maskz_loadu_epi32(lanes, list.as_ptr().add(c) as *const _);
            let offsets = _mm512_mullo_epi32(idx, _mm512_set1_epi32(size_of::<Ray>() as i32));
            let field = |at: usize| gather_field(base, offsets, lanes, at);
            // Padding lanes: a ray along the shear axis from the origin with an empty range.
            let o = axes.map(|a| field(offset_of!(Ray, origin) + 4 * a));
            let d = axes.map(|a| field(offset_of!(Ray, dir) + 4 * a));
            let dz = _mm512_mask_mov_ps(one, lanes, d[2]);
            let t_max = _mm512_mask_mov_ps(
                _mm512_set1_ps(f32::NEG_INFINITY),
                lanes,
                field(offset_of!(Ray, t_max)),
            );
            for (k, ok) in o.into_iter().enumerate() {
                store(&mut self.o[k], c, ok);
            }
            // IEEE division rounds the same in every lane as in scalar code.
            store(&mut self.s[0], c, _mm512_div_ps(d[0], dz));
            store(&mut self.s[1], c, _mm512_div_ps(d[1], dz));
            store(&mut self.s[2], c, _mm512_div_ps(one, dz));
            store(&mut self.inv_xy[0], c, _mm512_div_ps(one, safe(d[0])));
            store(&mut self.inv_xy[1], c, _mm512_div_ps(one, safe(d[1])));
            store(&mut self.t_min, c, field(offset_of!(Ray, t_min)));
            store(&mut self.t, c, t_max);
        }
    }

    /// Finds each ray's nearest hit among all triangles of `mesh` in its `(t_min, t_max)`,
    /// or with `any` some hit (a ray with one tests no further group), group by group;
    /// then divides out the barycentrics.
    #[target_feature(enable = "avx512f,popcnt")]
    unsafe fn trace(&mut self, mesh: &SmallMesh, any: bool) {
        for g in &mesh.groups {
            let entering = self.entering_rays(g, any);
            for p in (0..entering).step_by(RAYS16) {
                let lanes = tail_mask(entering - p);
                let idx =
                    _mm512_maskz_loadu_epi32(lanes, self.entering.as_ptr().add(p) as *const _);
                self.test_group(mesh, g, idx, lanes, any);
            }
        }
        // The barycentrics of vertices 1 and 2, divided out once: the same quotients as the
        // single-ray test's (lanes without a hit divide stale values, never read).
        for c in (0..self.len).step_by(RAYS16) {
            let (det, v, w) = (load(&self.det, c), load(&self.v, c), load(&self.w, c));
            store(&mut self.v, c, _mm512_div_ps(v, det));
            store(&mut self.w, c, _mm512_div_ps(w, det));
        }
    }

    /// Compacts the stream indices of the rays that enter `g`'s box before their best hit
    /// (with `any`, of those without a hit) into `entering`; returns their number.
    #[inline(always)]
    unsafe fn entering_rays(&mut self, g: &MeshGroup, any: bool) -> usize {
        // Locals, so that the stores below cannot be taken to change them.
        let (o, inv) = (&self.o, [&self.inv_xy[0], &self.inv_xy[1], &self.s[2]]);
        let (t_min, t, id) = (&self.t_min, &self.t, &self.id);
        let out = self.entering.as_mut_ptr();
        let mut entering = 0;
        let mut at = iota();
        for c in (0..self.len).step_by(RAYS16) {
            let mut limit = load(t, c);
            if any {
                let found = _mm512_cmpneq_epi32_mask(loadi(id, c), _mm512_set1_epi32(-1));
                limit = _mm512_mask_mov_ps(limit, found, _mm512_set1_ps(f32::NEG_INFINITY));
            }
            let o = [load(&o[0], c), load(&o[1], c), load(&o[2], c)];
            let inv = [load(inv[0], c), load(inv[1], c), load(inv[2], c)];
            // Padding lanes have an empty range and enter nothing.
            let lanes = self.enters(g, o, inv, load(t_min, c), limit);
            // `entering` has a slot for every ray and sixteen to spare, and each ray enters
            // at most once per group.
            let packed = _mm512_maskz_compress_epi32(lanes, at);
            _mm512_storeu_si512(out.add(entering) as *mut _, packed);
            entering += lanes.count_ones() as usize;
            at = _mm512_add_epi32(at, _mm512_set1_epi32(RAYS16 as i32));
        }
        entering
    }

    /// The lanes whose rays enter `g`'s box within `(t_min, limit)`: the slab test of the
    /// tree's nodes (`BoxRay`), far distances scaled by the same rounding allowance, so
    /// that no hit the triangle test would report is passed over.
    #[inline(always)]
    unsafe fn enters(
        &self,
        g: &MeshGroup,
        o: [__m512; 3],
        inv: [__m512; 3],
        t_min: __m512,
        limit: __m512,
    ) -> u16 {
        let axes = [self.kx.index(), self.ky.index(), self.kz.index()];
        let robust = _mm512_set1_ps(ROBUST_FAR);
        let (mut near, mut far) = (t_min, limit);
        for k in 0..3 {
            let a = axes[k];
            let lo = _mm512_mul_ps(_mm512_sub_ps(_mm512_set1_ps(g.lo[a]), o[k]), inv[k]);
            let hi = _mm512_mul_ps(_mm512_sub_ps(_mm512_set1_ps(g.hi[a]), o[k]), inv[k]);
            near = _mm512_max_ps(near, _mm512_min_ps(lo, hi));
            far = _mm512_min_ps(far, _mm512_mul_ps(_mm512_max_ps(lo, hi), robust));
        }
        _mm512_cmp_ps_mask::<_CMP_LE_OQ>(near, far)
    }

    /// Tests the rays at stream indices `idx` (its `lanes`) against `g`'s triangles: their
    /// packet and best distances gathered, the group tested, and the lanes' new best hits
    /// scattered back.
    #[inline(always)]
    unsafe fn test_group(
        &mut self,
        mesh: &SmallMesh,
        g: &MeshGroup,
        idx: __m512i,
        lanes: u16,
        any: bool,
    ) {
        let gather = |a: &[f32]| {
            _mm512_mask_i32gather_ps::<4>(_mm512_setzero_ps(), lanes, idx, a.as_ptr() as *const _)
        };
        let packet = RayPacket16 {
            o: [gather(&self.o[0]), gather(&self.o[1]), gather(&self.o[2])],
            s: [gather(&self.s[0]), gather(&self.s[1]), gather(&self.s[2])],
            t_min: gather(&self.t_min),
        };
        // The rest of a best hit is needed only from lanes that find a nearer one.
        let zero = _mm512_setzero_ps();
        let mut best = Best16 {
            t: gather(&self.t),
            v: zero,
            w: zero,
            det: zero,
            id: _mm512_setzero_si512(),
        };
        let hit = packet.test_group(mesh, g, [self.kx, self.ky, self.kz], lanes, any, &mut best);
        let scatter = |a: &mut [f32], x: __m512| {
            _mm512_mask_i32scatter_ps::<4>(a.as_mut_ptr() as *mut _, hit, idx, x)
        };
        scatter(&mut self.t, best.t);
        scatter(&mut self.v, best.v);
        scatter(&mut self.w, best.w);
        scatter(&mut self.det, best.det);
        _mm512_mask_i32scatter_epi32::<4>(self.id.as_mut_ptr() as *mut _, hit, idx, best.id);
    }

    /// Ray `j`'s hit after [`RayStream16::trace`].
    #[inline(always)]
    fn hit(&self, j: usize) -> Option<Hit> {
        (self.id[j] != -1).then(|| Hit {
            t: self.t[j],
            prim: self.id[j] as u32,
            u: self.v[j],
            v: self.w[j],
        })
    }
}

impl RayPacket16 {
    /// Vertex `j` of `mesh` relative to each ray's origin, sheared so the ray runs along +z.
    #[inline(always)]
    unsafe fn shear(&self, mesh: &SmallMesh, [kx, ky, kz]: [Axis; 3], j: usize) -> [__m512; 3] {
        // `j` is below the vertex count, and axes are `Axis` (below 3).
        let at = |axis: Axis| _mm512_set1_ps(*mesh.v.get_unchecked(axis.index()).get_unchecked(j));
        let (px, py, pz) = (at(kx), at(ky), at(kz));
        let az = _mm512_sub_ps(pz, self.o[2]);
        let x = _mm512_sub_ps(_mm512_sub_ps(px, self.o[0]), _mm512_mul_ps(self.s[0], az));
        let y = _mm512_sub_ps(_mm512_sub_ps(py, self.o[1]), _mm512_mul_ps(self.s[1], az));
        [x, y, _mm512_mul_ps(self.s[2], az)]
    }

    /// Tests the `lanes` against `g`'s triangles in order, lowering `best` to nearer hits
    /// (with `any`, ending once every lane has one); returns the lanes it changed.
    #[inline(always)]
    unsafe fn test_group(
        &self,
        mesh: &SmallMesh,
        g: &MeshGroup,
        axes: [Axis; 3],
        lanes: u16,
        any: bool,
        best: &mut Best16,
    ) -> u16 {
        let mut sheared = [MaybeUninit::<[__m512; 3]>::uninit(); MAX_GROUP_VERTICES];
        let first = g.first_vertex as usize;
        // A group has at most `MAX_GROUP_VERTICES` vertices, within the mesh's (both checked
        // by `SmallMesh`); its triangles index only those, whose slots are written here.
        for (k, slot) in sheared
            .iter_mut()
            .enumerate()
            .take(g.end_vertex as usize - first)
        {
            slot.write(self.shear(mesh, axes, first + k));
        }
        let vertex = |i: u8| sheared.get_unchecked(i as usize - first).assume_init_ref();
        let mut found: u16 = 0;
        let tris = mesh
            .tris
            .get_unchecked(g.first_tri as usize..g.end_tri as usize);
        for &(corners, id) in tris {
            let [ax, ay, az] = *vertex(corners[0]);
            let [bx, by, bz] = *vertex(corners[1]);
            let [cx, cy, cz] = *vertex(corners[2]);
            let mut u = _mm512_sub_ps(_mm512_mul_ps(cx, by), _mm512_mul_ps(cy, bx));
            let mut v = _mm512_sub_ps(_mm512_mul_ps(ax, cy), _mm512_mul_ps(ay, cx));
            let mut w = _mm512_sub_ps(_mm512_mul_ps(bx, ay), _mm512_mul_ps(by, ax));
            let (mut inside, on_edge) = edge_signs(u, v, w);
            // Rare (a ray through an edge or vertex in f32): the exact redo of the
            // single-ray test.
            if on_edge & lanes != 0 {
                [u, v, w] = redo_zero_edge_lanes([u, v, w], [ax, ay, bx, by, cx, cy]);
                inside = edge_signs(u, v, w).0;
            }
            let det = _mm512_add_ps(_mm512_add_ps(u, v), w);
            let t_scaled = _mm512_add_ps(
                _mm512_add_ps(_mm512_mul_ps(u, az), _mm512_mul_ps(v, bz)),
                _mm512_mul_ps(w, cz),
            );
            let t = _mm512_div_ps(t_scaled, det);
            // Strictly nearer than the best so far: the first of equal hits stays.
            let hit = _mm512_mask_cmp_ps_mask::<_CMP_GT_OQ>(inside & lanes, t, self.t_min);
            let hit = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(hit, t, best.t);
            best.t = _mm512_mask_mov_ps(best.t, hit, t);
            best.v = _mm512_mask_mov_ps(best.v, hit, v);
            best.w = _mm512_mask_mov_ps(best.w, hit, w);
            best.det = _mm512_mask_mov_ps(best.det, hit, det);
            best.id = _mm512_mask_mov_epi32(best.id, hit, _mm512_set1_epi32(id as i32));
            found |= hit;
            if any && found == lanes {
                break;
            }
        }
        found
    }
}

/// The [`shear_class`] of sixteen directions, given by component: the same comparisons as
/// `dominant_axis`, lane by lane.
#[inline(always)]
unsafe fn classes16(dx: __m512, dy: __m512, dz: __m512) -> __m512i {
    let abs = |x: __m512| _mm512_andnot_ps(_mm512_set1_ps(-0.0), x);
    let (ax, ay, az) = (abs(dx), abs(dy), abs(dz));
    // `dominant_axis`: y if |y| > |x|, then z if |z| beats the larger of those two.
    let y_over_x = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(ay, ax);
    let larger = _mm512_mask_mov_ps(ax, y_over_x, ay);
    let z_over = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(az, larger);
    let k = _mm512_mask_mov_epi32(
        _mm512_maskz_mov_epi32(y_over_x, _mm512_set1_epi32(1)),
        z_over,
        _mm512_set1_epi32(2),
    );
    let dk = _mm512_mask_mov_ps(_mm512_mask_mov_ps(dx, y_over_x, dy), z_over, dz);
    let negative = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(dk, _mm512_setzero_ps());
    _mm512_mask_add_epi32(
        _mm512_add_epi32(k, k),
        negative,
        _mm512_add_epi32(k, k),
        _mm512_set1_epi32(1),
    )
}

/// The f32 field at byte offset `field` of the rays at byte `offsets` from `base`, in
/// `lanes` (zero elsewhere).
#[inline(always)]
unsafe fn gather_field(base: *const u8, offsets: __m512i, lanes: u16, field: usize) -> __m512 {
    let at = _mm512_add_epi32(offsets, _mm512_set1_epi32(field as i32));
    _mm512_mask_i32gather_ps::<1>(_mm512_setzero_ps(), lanes, at, base as *const _)
}

/// Direction components below 1e-20 in size made 1e-20 with their sign, as `BoxRay::new`
/// does: no 0 * inf NaN in the slab test.
#[inline(always)]
unsafe fn safe(d: __m512) -> __m512 {
    let sign = _mm512_set1_ps(-0.0);
    let tiny = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(_mm512_andnot_ps(sign, d), _mm512_set1_ps(1e-20));
    let tiny_d = _mm512_or_ps(_mm512_and_ps(sign, d), _mm512_set1_ps(1e-20));
    _mm512_mask_mov_ps(d, tiny, tiny_d)
}

/// Lanes where u, v and w share a sign, a zero counting as either, and of those the lanes
/// where one of them is zero (on an edge or vertex, in f32): then the smallest (all >= 0) or
/// the largest (all <= 0) is that zero.
#[inline(always)]
unsafe fn edge_signs(u: __m512, v: __m512, w: __m512) -> (u16, u16) {
    let zero = _mm512_setzero_ps();
    let min = _mm512_min_ps(_mm512_min_ps(u, v), w);
    let max = _mm512_max_ps(_mm512_max_ps(u, v), w);
    let above = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(min, zero);
    let below = _mm512_cmp_ps_mask::<_CMP_LE_OQ>(max, zero);
    let on_edge = _mm512_mask_cmp_ps_mask::<_CMP_EQ_OQ>(above, min, zero)
        | _mm512_mask_cmp_ps_mask::<_CMP_EQ_OQ>(below, max, zero);
    (above | below, on_edge)
}

/// The first `n` of sixteen lanes (all for `n >= 16`).
#[inline(always)]
fn tail_mask(n: usize) -> u16 {
    if n >= RAYS16 {
        u16::MAX
    } else {
        ((1u32 << n) - 1) as u16
    }
}

/// Lane numbers 0 to 15.
#[inline(always)]
unsafe fn iota() -> __m512i {
    _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
}

/// Sixteen lanes of `x` from index `at`.
#[inline(always)]
unsafe fn load(x: &[f32], at: usize) -> __m512 {
    debug_assert!(at + RAYS16 <= x.len());
    _mm512_loadu_ps(x.as_ptr().add(at))
}

/// Sixteen lanes of `x` from index `at`.
#[inline(always)]
unsafe fn loadi(x: &[i32], at: usize) -> __m512i {
    debug_assert!(at + RAYS16 <= x.len());
    _mm512_loadu_si512(x.as_ptr().add(at) as *const _)
}

/// Stores sixteen lanes into `x` from index `at`.
#[inline(always)]
unsafe fn store(x: &mut [f32], at: usize, v: __m512) {
    debug_assert!(at + RAYS16 <= x.len());
    _mm512_storeu_ps(x.as_mut_ptr().add(at), v)
}

#[cfg(test)]
mod tests;
