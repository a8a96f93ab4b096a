//! The slab test of one 8-wide node, in three versions: AVX2 (one 8-lane pass, selected at run
//! time), SSE2 (two 4-lane passes; the x86-64 baseline, always present) and portable scalar
//! code for other architectures. All compute `(plane - origin) * inv_dir` per near slab and
//! `(plane - origin) * inv_dir_far` per far slab, so they agree bit for bit.
//!
//! A ray parallel to a slab (a zero direction component) is inside it everywhere or nowhere.
//! On the near side a tiny stand-in for the zero gives that: a huge distance of the right
//! sign, or zero for an origin on the plane, which no ray's `t_min` is below. On the far side
//! zero would be wrong for an origin on the far plane (a ray in a box's face would miss it),
//! so the far side takes the inverse of such a component (below 1e-20 in size) as an
//! infinity of its sign: a far distance of plus or minus infinity, and for an origin on the
//! plane 0 times infinity, NaN, which the test counts as entering (`!(near > far)`).

use super::node::{WideNode, WIDTH};
use crate::math::Ray;

/// Per-ray constants of the slab test.
#[derive(Clone, Copy, Debug)]
pub struct BoxRay {
    origin: [f32; 3],
    inv_dir: [f32; 3],
    /// `inv_dir` scaled by [`ROBUST_FAR`] for the far slabs: the robust far distance in one
    /// multiplication (Ize 2013) instead of a second one after the minimum, which would lie on
    /// the test's critical path. Zero components give infinities ([`far_inverse`]).
    inv_dir_far: [f32; 3],
    /// Per axis: the index in [`WideNode::planes`] of the near and far planes (the upper
    /// plane is near when the direction is negative), so no kernel branches on the sign.
    near: [usize; 3],
    far: [usize; 3],
    t_min: f32,
}

/// The far slabs' inverse direction component for the component `d` whose near-slab inverse
/// (tiny stand-in for zero) is `inv`: `inv` scaled by [`ROBUST_FAR`], or where the stand-in
/// was used, infinity with the sign of `d` (see the module): no division, which would cost
/// more per ray than the rest of the set-up.
#[inline(always)]
fn far_inverse(d: f32, inv: f32) -> f32 {
    if d.abs() < 1e-20 {
        f32::INFINITY.copysign(d)
    } else {
        inv * ROBUST_FAR
    }
}

/// Far distances are scaled up by this so rounding never makes a ray miss a box it grazes
/// (3 ulps, after Ize 2013, "Robust BVH ray traversal").
pub(crate) const ROBUST_FAR: f32 = 1.0 + 3.0 * f32::EPSILON;

impl BoxRay {
    /// Precomputes for `ray`. For the near slabs, zero direction components become tiny ones
    /// of the same sign, so no 0 * inf NaN can occur there; the far slabs keep them (see the
    /// module).
    #[inline(always)]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.dir.to_array();
        let safe = |x: f32| {
            if x.abs() < 1e-20 {
                1e-20f32.copysign(x)
            } else {
                x
            }
        };
        let inv_dir = [1.0 / safe(d[0]), 1.0 / safe(d[1]), 1.0 / safe(d[2])];
        BoxRay {
            origin: ray.origin.to_array(),
            inv_dir,
            inv_dir_far: [0, 1, 2].map(|a| far_inverse(d[a], inv_dir[a])),
            // The sign bit, as `copysign` above uses it: -0.0 must count as negative.
            near: [0, 1, 2].map(|a| a + 3 * d[a].is_sign_negative() as usize),
            far: [0, 1, 2].map(|a| a + 3 * d[a].is_sign_positive() as usize),
            t_min: ray.t_min,
        }
    }

    /// Per axis, the index in [`WideNode::planes`] of the near plane (the far one is 3 away),
    /// which every ray with the same direction signs shares.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(super) fn near(&self) -> [usize; 3] {
        self.near
    }

    /// Per axis, the index of the far plane.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(super) fn far(&self) -> [usize; 3] {
        self.far
    }

    /// Origin, inverse direction, far-slab inverse direction and t_min, as the kernels use
    /// them (for packets of rays, which lay several rays' values side by side).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(super) fn values(&self) -> ([f32; 3], [f32; 3], [f32; 3], f32) {
        (self.origin, self.inv_dir, self.inv_dir_far, self.t_min)
    }

    /// Near and far plane arrays of `axis` for this ray's direction.
    #[inline(always)]
    fn planes<'a>(&self, n: &'a WideNode, axis: usize) -> (&'a [f32; WIDTH], &'a [f32; WIDTH]) {
        let p = n.planes();
        let (near, far) = (self.near[axis], self.far[axis]);
        debug_assert!(near < p.len() && far < p.len());
        // SAFETY: `new` sets every index to `axis + 3 * bit` (at most 5, and `planes` has six
        // arrays), and nothing else writes them. Unchecked because a batch of interleaved
        // rays reloads them at every node, where six bounds checks cost more than the loads.
        unsafe { (p.get_unchecked(near), p.get_unchecked(far)) }
    }
}

/// A node slab test: the mask of children the ray enters before `t_max`, and entry distances.
pub trait NodeKernel {
    /// The per-ray constants in the kernel's own form (broadcast once per ray, not per node).
    type Prepared;

    /// Prepares a ray.
    ///
    /// # Safety
    /// The CPU must support the kernel's instruction set (see [`crate::simd::level`]).
    unsafe fn prepare(r: &BoxRay) -> Self::Prepared;

    /// Tests all eight children.
    ///
    /// # Safety
    /// The CPU must support the kernel's instruction set (see [`crate::simd::level`]).
    unsafe fn intersect(n: &WideNode, r: &Self::Prepared, t_max: f32) -> (u32, [f32; WIDTH]);
}

/// Scalar code; LLVM may vectorise it. The baseline off x86-64, and the reference in tests.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
pub struct Portable;

impl NodeKernel for Portable {
    type Prepared = BoxRay;

    #[inline(always)]
    unsafe fn prepare(r: &BoxRay) -> BoxRay {
        *r
    }

    #[inline(always)]
    unsafe fn intersect(n: &WideNode, r: &BoxRay, t_max: f32) -> (u32, [f32; WIDTH]) {
        let (nx, fx) = r.planes(n, 0);
        let (ny, fy) = r.planes(n, 1);
        let (nz, fz) = r.planes(n, 2);
        let [ox, oy, oz] = r.origin;
        let [ix, iy, iz] = r.inv_dir;
        let [jx, jy, jz] = r.inv_dir_far;
        let t_far = t_max * ROBUST_FAR;
        let max = |a: f32, b: f32| if a > b { a } else { b };
        let min = |a: f32, b: f32| if a < b { a } else { b };
        let mut t_near = [0.0f32; WIDTH];
        let mut mask = 0u32;
        for i in 0..WIDTH {
            let tn = max(
                max((nx[i] - ox) * ix, (ny[i] - oy) * iy),
                max((nz[i] - oz) * iz, r.t_min),
            );
            let tf = min(
                min((fx[i] - ox) * jx, (fy[i] - oy) * jy),
                min((fz[i] - oz) * jz, t_far),
            );
            t_near[i] = tn;
            // Not `tn <= tf`: a NaN far distance (see the module) enters.
            mask |= (!(tn > tf) as u32) << i;
        }
        (mask, t_near)
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx2, Sse};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::*;
    use std::arch::x86_64::*;

    /// Two 4-lane passes with SSE2 (every x86-64 CPU).
    pub struct Sse;

    impl NodeKernel for Sse {
        type Prepared = BoxRay;

        #[inline(always)]
        unsafe fn prepare(r: &BoxRay) -> BoxRay {
            *r
        }

        #[inline(always)]
        unsafe fn intersect(n: &WideNode, r: &BoxRay, t_max: f32) -> (u32, [f32; WIDTH]) {
            let (nx, fx) = r.planes(n, 0);
            let (ny, fy) = r.planes(n, 1);
            let (nz, fz) = r.planes(n, 2);
            let o = [
                _mm_set1_ps(r.origin[0]),
                _mm_set1_ps(r.origin[1]),
                _mm_set1_ps(r.origin[2]),
            ];
            let inv = r.inv_dir.map(|i| _mm_set1_ps(i));
            let inv_far = r.inv_dir_far.map(|i| _mm_set1_ps(i));
            let (tmin, t_far) = (_mm_set1_ps(r.t_min), _mm_set1_ps(t_max * ROBUST_FAR));
            let mut t_near = [0.0f32; WIDTH];
            let mut mask = 0u32;
            for h in 0..2 {
                let slab = |p: &[f32; WIDTH], a: usize, inv: &[__m128; 3]| {
                    _mm_mul_ps(
                        _mm_sub_ps(_mm_loadu_ps(p.as_ptr().add(4 * h)), o[a]),
                        inv[a],
                    )
                };
                let tn = _mm_max_ps(
                    _mm_max_ps(slab(nx, 0, &inv), slab(ny, 1, &inv)),
                    _mm_max_ps(slab(nz, 2, &inv), tmin),
                );
                let tf = _mm_min_ps(
                    _mm_min_ps(slab(fx, 0, &inv_far), slab(fy, 1, &inv_far)),
                    _mm_min_ps(slab(fz, 2, &inv_far), t_far),
                );
                let hit = _mm_cmpngt_ps(tn, tf);
                _mm_storeu_ps(t_near.as_mut_ptr().add(4 * h), tn);
                mask |= (_mm_movemask_ps(hit) as u32) << (4 * h);
            }
            (mask, t_near)
        }
    }

    /// One 8-lane pass with AVX2.
    pub struct Avx2;

    /// The AVX2 kernel's ray: origin, inverse directions and t_min broadcast to 8 lanes.
    #[derive(Clone, Copy)]
    pub struct Avx2Ray {
        ray: BoxRay,
        o: [__m256; 3],
        inv: [__m256; 3],
        inv_far: [__m256; 3],
        t_min: __m256,
    }

    impl NodeKernel for Avx2 {
        type Prepared = Avx2Ray;

        #[inline(always)]
        unsafe fn prepare(r: &BoxRay) -> Avx2Ray {
            Avx2Ray {
                ray: *r,
                o: [
                    _mm256_set1_ps(r.origin[0]),
                    _mm256_set1_ps(r.origin[1]),
                    _mm256_set1_ps(r.origin[2]),
                ],
                inv: r.inv_dir.map(|i| _mm256_set1_ps(i)),
                inv_far: r.inv_dir_far.map(|i| _mm256_set1_ps(i)),
                t_min: _mm256_set1_ps(r.t_min),
            }
        }

        /// Inlined into the traversal compiled for AVX2 (`WideBvh`'s dispatch), the only
        /// callers: a separate `#[target_feature]` function would not be inlined, and a call
        /// per node costs more than the test.
        #[inline(always)]
        unsafe fn intersect(n: &WideNode, p: &Avx2Ray, t_max: f32) -> (u32, [f32; WIDTH]) {
            let r = &p.ray;
            let (nx, fx) = r.planes(n, 0);
            let (ny, fy) = r.planes(n, 1);
            let (nz, fz) = r.planes(n, 2);
            let o = &p.o;
            // Planes are 32-byte aligned: WideNode is align(32) and each plane array is 32 bytes.
            let slab = |pl: &[f32; WIDTH], a: usize, inv: &[__m256; 3]| {
                _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(pl.as_ptr()), o[a]), inv[a])
            };
            let tn = _mm256_max_ps(
                _mm256_max_ps(slab(nx, 0, &p.inv), slab(ny, 1, &p.inv)),
                _mm256_max_ps(slab(nz, 2, &p.inv), p.t_min),
            );
            let tf = _mm256_min_ps(
                _mm256_min_ps(slab(fx, 0, &p.inv_far), slab(fy, 1, &p.inv_far)),
                _mm256_min_ps(slab(fz, 2, &p.inv_far), _mm256_set1_ps(t_max * ROBUST_FAR)),
            );
            let hit = _mm256_cmp_ps::<_CMP_NGT_UQ>(tn, tf);
            let mut t_near = [0.0f32; WIDTH];
            _mm256_storeu_ps(t_near.as_mut_ptr(), tn);
            (_mm256_movemask_ps(hit) as u32, t_near)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Aabb, Vec3};
    use crate::sampling::Pcg32;

    /// The exact slab test, a ray parallel to a slab inside it where its origin is (on a
    /// face included) and nowhere else.
    fn enters(b: &Aabb, ray: &Ray) -> bool {
        let (o, d) = (ray.origin.to_array(), ray.dir.to_array());
        let (lo, hi) = (b.min.to_array(), b.max.to_array());
        let (mut near, mut far) = (ray.t_min, ray.t_max);
        for a in 0..3 {
            if d[a] == 0.0 {
                if o[a] < lo[a] || o[a] > hi[a] {
                    return false;
                }
                continue;
            }
            let (t0, t1) = ((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
            near = near.max(t0.min(t1));
            far = far.min(t0.max(t1));
        }
        near <= far
    }

    #[test]
    fn all_kernels_agree_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        let avx2 = crate::test_support::simd_level_runs(crate::simd::Level::Avx2);
        let mut rng = Pcg32::new(8, 8);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 4.0 - 2.0;
        for k in 0..5000 {
            let mut node = WideNode::EMPTY;
            let boxes: Vec<Aabb> = (0..(k % 8 + 1))
                .map(|_| Aabb::from_points(v(), v()))
                .collect();
            for (i, b) in boxes.iter().enumerate() {
                node.set(i, b, super::super::node::ChildWord::inner(i as u32));
            }
            let mut d = v();
            let mut o = v() * 2.0;
            if k % 3 == 0 {
                d.z = 0.0;
                // Every other such ray lies in the plane of a face of the first child's box
                // and enters the box through that face's edge.
                if k % 2 == 0 {
                    let b = boxes[0];
                    o.z = if k % 4 == 0 { b.max.z } else { b.min.z };
                    (o.x, d.x) = (b.min.x - 0.5, d.x.abs() + 0.1);
                    (o.y, d.y) = ((b.min.y + b.max.y) * 0.5, 0.0);
                }
            }
            if k % 7 == 0 {
                d.z = -0.0;
            }
            let ray = Ray {
                t_max: if k % 2 == 0 { 1.5 } else { f32::INFINITY },
                ..Ray::new(o, d)
            };
            let r = BoxRay::new(&ray);
            // SAFETY: the portable kernel needs nothing; SSE2 is baseline on x86-64; AVX2 is
            // checked before use.
            let want = unsafe { Portable::intersect(&node, &Portable::prepare(&r), ray.t_max) };
            // Children beyond the filled ones are empty and never hit.
            assert_eq!(want.0 >> (k % 8 + 1), 0);
            // Every child the exact slab test enters is entered (the kernels may enter a
            // few more: their far distances have a rounding allowance).
            for (i, b) in boxes.iter().enumerate() {
                if enters(b, &ray) {
                    assert_eq!(want.0 >> i & 1, 1, "child {i} of {b:?}, {ray:?}");
                }
            }
            #[cfg(target_arch = "x86_64")]
            {
                let sse = unsafe { Sse::intersect(&node, &Sse::prepare(&r), ray.t_max) };
                assert_eq!(sse.0, want.0);
                for i in 0..WIDTH {
                    if want.0 >> i & 1 == 1 {
                        assert_eq!(sse.1[i].to_bits(), want.1[i].to_bits());
                    }
                }
                if avx2 {
                    let avx = unsafe { Avx2::intersect(&node, &Avx2::prepare(&r), ray.t_max) };
                    assert_eq!(avx.0, want.0);
                    for i in 0..WIDTH {
                        if want.0 >> i & 1 == 1 {
                            assert_eq!(avx.1[i].to_bits(), want.1[i].to_bits());
                        }
                    }
                }
            }
        }
    }
}
