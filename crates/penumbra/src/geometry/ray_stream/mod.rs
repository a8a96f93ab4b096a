//! A batch of rays streamed through a small mesh, a packet of rays to a SIMD register
//! (sixteen with AVX-512, eight with AVX2; [`isa`]): the watertight test of
//! [`super::Triangle4`] (and of [`super::ray_packet`]), one ray per lane. Every lane does the
//! same operations in the same order on the same values as the single-ray test, so each
//! ray's t, u and v are those it would get alone, at either width (bit for bit, but for the
//! sign of a zero: see below); of several triangles at exactly the same t, the first in the
//! mesh's order is kept.
//!
//! The rays are sorted by shear class, their direction's dominant axis (the rays of a
//! packet must share their shear axes). The single-ray test swaps the other two axes where
//! the dominant component is negative, to keep the winding; a lane here does not, and its
//! edge functions come out as exactly the negated ones (an IEEE difference is antisymmetric,
//! its products the same), and so do their sum and the scaled distance, whose quotients (the
//! distance and the barycentrics) are therefore the same, except that a zero may have the
//! other sign. Both signs of a dominant axis then share a class, and packets fill twice as
//! well. Each class is streamed through the mesh's groups of triangles ([`SmallMesh`]): for
//! each group in turn, every ray of the stream is slab-tested against the group's box (a
//! register of rays at a time, against its best hit so far), the rays that enter it are
//! compacted into packets, and only those packets test the group's triangles. Rays inside a
//! room cross one or two of its walls and miss most of its furniture, and a shadow ray
//! reaches none of the walls, so a ray tests a few of a mesh's triangles rather than all of
//! them, while each packet still fills its lanes (a packet of incoherent rays tested in place
//! would enter nearly every box).

mod isa;
mod packet;

use isa::{Avx2, Avx512, StreamIsa};
use packet::{Best, RayPacket};

use super::small_mesh::{MeshGroup, SmallMesh, GROUP_MAX};
use super::stream_counts::{self, StreamCounts};
use super::triangle::Axis;
use super::Hit;
use crate::accel::wide::ROBUST_FAR;
use crate::math::Ray;
use std::mem::{offset_of, size_of};

/// The stream's arrays are padded to a multiple of this (the widest register's lanes).
const PAD: usize = 16;

/// Classes with fewer rays than a quarter of a packet are left to the caller (their
/// packets would be nearly empty).
const MIN_STREAM_QUARTERS: usize = 4;

/// Rays sorted at a time: bounds the scratch arrays and keeps byte offsets in an `i32`.
const BLOCK: usize = 4096;

/// The lists of [`RayStreams`]: three shear classes, then the rays with a direction component
/// below 1e-20 in size, which are left to the caller. The slab tests here take such a
/// component as a tiny one (as the tree's near sides do), so a ray lying in the plane of a
/// group box's far face would pass it by. The tree's far sides take such a component's
/// inverse as an infinity (`accel/wide/kernel.rs`); doing that here (planes chosen per lane by
/// the direction's sign) cost every ray (0.85x on the Mitsuba box), for rays that a path
/// tracer all but never makes.
const LISTS: usize = 4;
/// The list of rays with a zero (or below 1e-20) direction component.
const GRAZING: usize = 3;

/// The f32 fields of a [`Ray`] among the first eight, which the streams read as one record
/// ([`StreamIsa::load_records`]): origin, direction (three each), `t_min`, `t_max`.
const ORIGIN: usize = 0;
const DIR: usize = 3;
const T_MIN: usize = 6;
const T_MAX: usize = 7;
const _: () = assert!(
    offset_of!(Ray, origin) == 4 * ORIGIN
        && offset_of!(Ray, dir) == 4 * DIR
        && offset_of!(Ray, t_min) == 4 * T_MIN
        && offset_of!(Ray, t_max) == 4 * T_MAX
        && size_of::<Ray>() >= 32
);

/// Most vertices in one group of a [`SmallMesh`].
const MAX_GROUP_VERTICES: usize = 3 * GROUP_MAX;

/// The shear class of `ray`: its direction's dominant axis (see the module's doc); rays of
/// a class share a packet. [`classes`] computes it for a register of rays at once; this is
/// the reference it is tested against.
#[cfg(test)]
fn shear_class(ray: &Ray) -> u8 {
    super::triangle::dominant_axis(ray.dir.to_array()) as u8
}

/// Per-thread scratch for streaming batches of rays: the ray indices of each shear class
/// (each list's count in its last slot) and the stream of one class. Its arrays grow to the
/// largest batch and are reused.
pub struct RayStreams {
    lists: [Vec<i32>; LISTS],
    stream: RayStream,
}

/// The rays of one shear class and their best hits so far, structure of arrays, each array
/// padded to a multiple of [`PAD`].
struct RayStream {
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
            stream: RayStream::new(),
        }
    }

    /// Traces `rays` against every triangle of `mesh`: `out(i, hit)` with each ray's nearest
    /// hit in its `(t_min, t_max)` (or with `any` some hit, of which only the primitive is
    /// answered: its distance is the ray's `t_max`, its barycentrics zero), except for the
    /// rays left to the caller (those of shear classes too small to pay, and those with a
    /// zero direction component: see [`LISTS`]), whose indices go to `left`: every ray
    /// below the AVX2 level. Sixteen rays to a packet at the AVX-512 level, eight at AVX2.
    /// Returns the work done (also added to [`super::stream_counts`]).
    pub fn trace(
        &mut self,
        rays: &[Ray],
        mesh: &SmallMesh,
        any: bool,
        out: &mut impl FnMut(usize, Option<Hit>),
        left: &mut Vec<usize>,
    ) -> StreamCounts {
        // SAFETY (both lane arms): each ISA runs at the level that has its instructions.
        crate::simd::dispatch!(
            avx512 => unsafe { self.trace_at::<Avx512>(rays, mesh, any, out, left) },
            avx2 => unsafe { self.trace_at::<Avx2>(rays, mesh, any, out, left) },
            baseline => {
                left.extend(0..rays.len());
                StreamCounts::default()
            },
        )
    }

    /// [`RayStreams::trace`] at `I`'s width.
    ///
    /// # Safety
    /// The CPU must support `I`'s level (see [`StreamIsa`]).
    #[inline(always)]
    unsafe fn trace_at<I: StreamIsa>(
        &mut self,
        rays: &[Ray],
        mesh: &SmallMesh,
        any: bool,
        out: &mut impl FnMut(usize, Option<Hit>),
        left: &mut Vec<usize>,
    ) -> StreamCounts {
        let mut counts = StreamCounts {
            rays: rays.len() as u64,
            ..StreamCounts::default()
        };
        for (b, block) in rays.chunks(BLOCK).enumerate() {
            self.sort::<I>(block);
            for c in 0..LISTS {
                let count = self.class_len(c);
                let list = &self.lists[c][..count];
                let first = b * BLOCK;
                if c == GRAZING || list.len() * MIN_STREAM_QUARTERS < I::LANES {
                    left.extend(list.iter().map(|&i| first + i as usize));
                    counts.left += list.len() as u64;
                    continue;
                }
                self.stream
                    .fill::<I>(block, list, [Axis::X, Axis::Y, Axis::Z][c]);
                self.stream.trace::<I>(mesh, any, &mut counts);
                for (j, &i) in list.iter().enumerate() {
                    out(first + i as usize, self.stream.hit(j, any));
                }
            }
        }
        stream_counts::add_to_totals(&counts, any);
        counts
    }

    /// The number of rays of class `c` after [`RayStreams::sort`] (kept in the list's
    /// spare last slot).
    fn class_len(&self, c: usize) -> usize {
        let list = &self.lists[c];
        list[list.len() - 1] as usize
    }

    /// Sorts `block`'s ray indices into the class lists (see [`LISTS`]), in order: the
    /// classes of a register of rays at once from their gathered directions, then each
    /// class's indices compacted.
    #[inline(always)]
    unsafe fn sort<I: StreamIsa>(&mut self, block: &[Ray]) {
        let n = block.len();
        let padded = n.div_ceil(PAD) * PAD;
        // A slot per ray, a register to spare for whole-register stores, and the count.
        for list in &mut self.lists {
            if list.len() < padded + PAD + 1 {
                list.resize(padded + PAD + 1, 0);
            }
        }
        let mut counts = [0usize; LISTS];
        let mut at = I::iota();
        let base = block.as_ptr() as *const u8;
        let stride = I::splat_i(size_of::<Ray>() as i32);
        for c in (0..n).step_by(I::LANES) {
            let lanes = I::first(n - c);
            let offsets = I::mul_i(at, stride);
            // The block's first ray, which lanes outside `lanes` may read, exists (n > 0).
            let r = I::load_records(lanes, offsets, base);
            let d = [r[DIR], r[DIR + 1], r[DIR + 2]];
            let grazing = I::or(I::or(tiny::<I>(d[0]), tiny::<I>(d[1])), tiny::<I>(d[2]));
            let class = I::select_i(
                grazing,
                I::splat_i(GRAZING as i32),
                classes::<I>(d[0], d[1], d[2]),
            );
            for (k, list) in self.lists.iter_mut().enumerate() {
                let of_k = I::and(lanes, I::eq_i(class, I::splat_i(k as i32)));
                I::compress_store_i(list.as_mut_ptr().add(counts[k]), of_k, at);
                counts[k] += I::bits(of_k).count_ones() as usize;
            }
            at = I::add_i(at, I::splat_i(I::LANES as i32));
        }
        for (list, count) in self.lists.iter_mut().zip(counts) {
            let last = list.len() - 1;
            list[last] = count as i32;
        }
    }
}

impl RayStream {
    /// An empty stream, whose arrays [`RayStream::fill`] grows and then reuses.
    fn new() -> RayStream {
        RayStream {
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

    /// Makes this the stream of `rays[i]` for each `i` of `list`, rays whose dominant axis
    /// is `kz`: sheared along the two axes that follow it, in order, whichever the sign.
    #[inline(always)]
    unsafe fn fill<I: StreamIsa>(&mut self, rays: &[Ray], list: &[i32], kz: Axis) {
        let len = list.len();
        let padded = len.div_ceil(PAD) * PAD;
        (self.kx, self.ky, self.kz, self.len) = (kz.next(), kz.next().next(), kz, len);
        let axes = [self.kx.index(), self.ky.index(), self.kz.index()];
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
        if self.entering.len() < padded + PAD {
            self.entering.resize(padded + PAD, 0);
        }
        let base = rays.as_ptr() as *const u8;
        let one = I::splat(1.0);
        let stride = I::splat_i(size_of::<Ray>() as i32);
        for c in (0..padded).step_by(I::LANES) {
            let lanes = I::first(len.saturating_sub(c));
            let idx = I::load_i_masked(lanes, list.as_ptr().add(c));
            let offsets = I::mul_i(idx, stride);
            // `rays` holds the list's rays, so its first, which lanes outside `lanes` may
            // read, exists.
            let r = I::load_records(lanes, offsets, base);
            // Padding lanes: a ray along the shear axis from the origin with an empty range.
            let o = axes.map(|a| r[ORIGIN + a]);
            let d = axes.map(|a| r[DIR + a]);
            let dz = I::select(lanes, d[2], one);
            let t_max = I::select(lanes, r[T_MAX], I::splat(f32::NEG_INFINITY));
            for (k, ok) in o.into_iter().enumerate() {
                store::<I>(&mut self.o[k], c, ok);
            }
            // IEEE division rounds the same in every lane as in scalar code.
            store::<I>(&mut self.s[0], c, I::div(d[0], dz));
            store::<I>(&mut self.s[1], c, I::div(d[1], dz));
            store::<I>(&mut self.s[2], c, I::div(one, dz));
            store::<I>(&mut self.inv_xy[0], c, I::div(one, safe::<I>(d[0])));
            store::<I>(&mut self.inv_xy[1], c, I::div(one, safe::<I>(d[1])));
            store::<I>(&mut self.t_min, c, r[T_MIN]);
            store::<I>(&mut self.t, c, t_max);
        }
    }

    /// Finds each ray's nearest hit among all triangles of `mesh` in its `(t_min, t_max)`,
    /// or with `any` some hit (a ray with one tests no further group), group by group;
    /// then divides out the barycentrics. Its work is added to `n`.
    #[inline(always)]
    unsafe fn trace<I: StreamIsa>(&mut self, mesh: &SmallMesh, any: bool, n: &mut StreamCounts) {
        for g in &mesh.groups {
            let entering = self.entering_rays::<I>(g, any);
            n.slab_tests += self.len as u64;
            n.entries += entering as u64;
            n.packets += entering.div_ceil(I::LANES) as u64;
            for p in (0..entering).step_by(I::LANES) {
                let lanes = I::first(entering - p);
                let idx = I::load_i_masked(lanes, self.entering.as_ptr().add(p));
                self.test_group::<I>(mesh, g, idx, lanes, any);
            }
        }
        if any {
            return;
        }
        // The barycentrics of vertices 1 and 2, divided out once: the same quotients as the
        // single-ray test's (lanes without a hit divide stale values, never read).
        for c in (0..self.len).step_by(I::LANES) {
            let det = load::<I>(&self.det, c);
            let (v, w) = (load::<I>(&self.v, c), load::<I>(&self.w, c));
            store::<I>(&mut self.v, c, I::div(v, det));
            store::<I>(&mut self.w, c, I::div(w, det));
        }
    }

    /// Compacts the stream indices of the rays that enter `g`'s box before their best hit
    /// (with `any`, of those without a hit) into `entering`; returns their number.
    #[inline(always)]
    unsafe fn entering_rays<I: StreamIsa>(&mut self, g: &MeshGroup, any: bool) -> usize {
        // Locals, so that the stores below cannot be taken to change them.
        let (o, inv) = (&self.o, [&self.inv_xy[0], &self.inv_xy[1], &self.s[2]]);
        let (t_min, t, id) = (&self.t_min, &self.t, &self.id);
        let out = self.entering.as_mut_ptr();
        let mut entering = 0;
        let mut at = I::iota();
        for c in (0..self.len).step_by(I::LANES) {
            let mut limit = load::<I>(t, c);
            if any {
                let none = I::eq_i(I::load_i(id.as_ptr().add(c)), I::splat_i(-1));
                limit = I::select(none, limit, I::splat(f32::NEG_INFINITY));
            }
            let o = [0, 1, 2].map(|k| load::<I>(&o[k], c));
            let inv = [0, 1, 2].map(|k| load::<I>(inv[k], c));
            // Padding lanes have an empty range and enter nothing.
            let lanes = self.enters::<I>(g, o, inv, load::<I>(t_min, c), limit);
            // `entering` has a slot for every ray and a register to spare, and each ray
            // enters at most once per group.
            I::compress_store_i(out.add(entering), lanes, at);
            entering += I::bits(lanes).count_ones() as usize;
            at = I::add_i(at, I::splat_i(I::LANES as i32));
        }
        entering
    }

    /// The lanes whose rays enter `g`'s box within `(t_min, limit)`: the slab test of the
    /// tree's nodes (`BoxRay`), far distances scaled by the same rounding allowance, so
    /// that no hit the triangle test would report is passed over.
    #[inline(always)]
    unsafe fn enters<I: StreamIsa>(
        &self,
        g: &MeshGroup,
        o: [I::F; 3],
        inv: [I::F; 3],
        t_min: I::F,
        limit: I::F,
    ) -> I::M {
        let axes = [self.kx.index(), self.ky.index(), self.kz.index()];
        let robust = I::splat(ROBUST_FAR);
        let (mut near, mut far) = (t_min, limit);
        for k in 0..3 {
            let a = axes[k];
            let lo = I::mul(I::sub(I::splat(g.lo[a]), o[k]), inv[k]);
            let hi = I::mul(I::sub(I::splat(g.hi[a]), o[k]), inv[k]);
            near = I::max(near, I::min(lo, hi));
            far = I::min(far, I::mul(I::max(lo, hi), robust));
        }
        I::le(near, far)
    }

    /// Tests the rays at stream indices `idx` (its `lanes`) against `g`'s triangles: their
    /// packet and best distances gathered, the group tested, and the lanes' new best hits
    /// scattered back.
    #[inline(always)]
    unsafe fn test_group<I: StreamIsa>(
        &mut self,
        mesh: &SmallMesh,
        g: &MeshGroup,
        idx: I::I,
        lanes: I::M,
        any: bool,
    ) {
        let gather = |a: &[f32]| I::gather(lanes, idx, a.as_ptr());
        let packet = RayPacket::<I> {
            o: [gather(&self.o[0]), gather(&self.o[1]), gather(&self.o[2])],
            s: [gather(&self.s[0]), gather(&self.s[1]), gather(&self.s[2])],
            t_min: gather(&self.t_min),
        };
        // The rest of a best hit is needed only from lanes that find a nearer one.
        let zero = I::splat(0.0);
        let mut best = Best::<I> {
            t: gather(&self.t),
            v: zero,
            w: zero,
            det: zero,
            id: I::splat_i(0),
        };
        let hit = packet.test_group(mesh, g, [self.kx, self.ky, self.kz], lanes, any, &mut best);
        let id = (self.id.as_mut_ptr(), best.id);
        // A shadow ray that has a hit tests no further group: its distance and barycentrics
        // are never read (scatters cost Zen 4 about twenty cycles each).
        if any {
            I::scatter_rows(hit, idx, [id]);
        } else {
            let row = |a: &mut [f32], x: I::F| (a.as_mut_ptr() as *mut i32, I::to_bits(x));
            let t = row(&mut self.t, best.t);
            let v = row(&mut self.v, best.v);
            let w = row(&mut self.w, best.w);
            let det = row(&mut self.det, best.det);
            I::scatter_rows(hit, idx, [id, t, v, w, det]);
        }
    }

    /// Ray `j`'s hit after [`RayStream::trace`]; with `any`, only its primitive (the
    /// distance is the ray's `t_max`, the barycentrics zero).
    #[inline(always)]
    fn hit(&self, j: usize, any: bool) -> Option<Hit> {
        (self.id[j] != -1).then(|| Hit {
            t: self.t[j],
            prim: self.id[j] as u32,
            u: if any { 0.0 } else { self.v[j] },
            v: if any { 0.0 } else { self.w[j] },
        })
    }
}

/// The [`shear_class`] of a register of directions, given by component: the same
/// comparisons as `dominant_axis`, lane by lane.
#[inline(always)]
unsafe fn classes<I: StreamIsa>(dx: I::F, dy: I::F, dz: I::F) -> I::I {
    let (ax, ay, az) = (I::abs(dx), I::abs(dy), I::abs(dz));
    // `dominant_axis`: y if |y| > |x|, then z if |z| beats the larger of those two.
    let y_over_x = I::gt(ay, ax);
    let larger = I::select(y_over_x, ay, ax);
    let z_over = I::gt(az, larger);
    I::select_i(
        z_over,
        I::splat_i(2),
        I::select_i(y_over_x, I::splat_i(1), I::splat_i(0)),
    )
}

/// Direction components below 1e-20 in size made 1e-20 with their sign, as `BoxRay::new`
/// does: no 0 * inf NaN in the slab test.
#[inline(always)]
unsafe fn safe<I: StreamIsa>(d: I::F) -> I::F {
    I::select(tiny::<I>(d), I::with_sign_of(I::splat(TINY), d), d)
}

/// Below this in size a direction component counts as zero in the slab tests (`BoxRay`'s
/// threshold).
const TINY: f32 = 1e-20;

/// The lanes of `d` below [`TINY`] in size.
#[inline(always)]
unsafe fn tiny<I: StreamIsa>(d: I::F) -> I::M {
    I::lt(I::abs(d), I::splat(TINY))
}

/// A register of lanes of `x` from index `at`.
#[inline(always)]
unsafe fn load<I: StreamIsa>(x: &[f32], at: usize) -> I::F {
    debug_assert!(at + I::LANES <= x.len());
    I::load(x.as_ptr().add(at))
}

/// Stores a register of lanes into `x` from index `at`.
#[inline(always)]
unsafe fn store<I: StreamIsa>(x: &mut [f32], at: usize, v: I::F) {
    debug_assert!(at + I::LANES <= x.len());
    I::store(x.as_mut_ptr().add(at), v)
}

#[cfg(test)]
mod tests;
