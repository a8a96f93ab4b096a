//! Eight rays against one triangle at a time, one ray per AVX2 lane: the watertight test of
//! [`super::Triangle4`] with the roles of the lanes swapped (there the lanes are triangles).
//! Every lane does the same operations in the same order on the same values as the
//! single-ray test, so each ray's t, u and v are bit for bit those it would get alone.

use super::triangle::Axis;
use super::triangle4::{Triangle4, TRIANGLE4_LANES};
use super::TriangleRay;
use crate::math::Ray;
use std::arch::x86_64::*;

/// Rays per packet (AVX2 lanes), as the packet traversal has them.
pub const RAYS: usize = crate::accel::wide::packet::PACKET;

/// The triangle-test constants of up to eight rays that share their shear axes.
pub struct TrianglePacket {
    kx: Axis,
    ky: Axis,
    kz: Axis,
    /// Origins in shear order, sheared direction terms, t_min: lane per ray.
    o: [__m256; 3],
    s: [__m256; 3],
    t_min: __m256,
}

impl TrianglePacket {
    /// The packet of `rays` (1 to 8), or `None` when their dominant axes or its sign differ.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[inline(always)]
    pub unsafe fn new(rays: &[Ray]) -> Option<TrianglePacket> {
        debug_assert!((1..=RAYS).contains(&rays.len()));
        let first = TriangleRay::new(&rays[0]);
        let mut o = [[0.0f32; RAYS]; 3];
        // Unused lanes: a ray along the shear axis from the origin (finite values; their
        // answers are masked off by the caller, which only asks for the packet's rays).
        let mut s = [[0.0f32; RAYS], [0.0; RAYS], [1.0; RAYS]];
        let mut t_min = [0.0f32; RAYS];
        for (r, ray) in rays.iter().enumerate() {
            let t = TriangleRay::new(ray);
            if (t.kx, t.ky, t.kz) != (first.kx, first.ky, first.kz) {
                return None;
            }
            for (lanes, x) in o.iter_mut().zip(t.origin_k) {
                lanes[r] = x;
            }
            s[0][r] = t.sx;
            s[1][r] = t.sy;
            s[2][r] = t.sz;
            t_min[r] = ray.t_min;
        }
        Some(TrianglePacket {
            kx: first.kx,
            ky: first.ky,
            kz: first.kz,
            o: [load(&o[0]), load(&o[1]), load(&o[2])],
            s: [load(&s[0]), load(&s[1]), load(&s[2])],
            t_min: load(&t_min),
        })
    }

    /// Vertex `k` of lane `lane` of `p` relative to each ray's origin, sheared so the ray runs
    /// along +z.
    #[inline(always)]
    unsafe fn shear(&self, p: &Triangle4, k: usize, lane: usize) -> (__m256, __m256, __m256) {
        // Indices below 3 (vertices) and 4 (lanes) by construction; axes are `Axis`.
        let vert = p.v.get_unchecked(k);
        let px = _mm256_set1_ps(*vert[self.kx.index()].get_unchecked(lane));
        let py = _mm256_set1_ps(*vert[self.ky.index()].get_unchecked(lane));
        let pz = _mm256_set1_ps(*vert[self.kz.index()].get_unchecked(lane));
        let az = _mm256_sub_ps(pz, self.o[2]);
        let x = _mm256_sub_ps(_mm256_sub_ps(px, self.o[0]), _mm256_mul_ps(self.s[0], az));
        let y = _mm256_sub_ps(_mm256_sub_ps(py, self.o[1]), _mm256_mul_ps(self.s[1], az));
        (x, y, _mm256_mul_ps(self.s[2], az))
    }

    /// Lane `lane` of packet `p` against the rays: the mask of lanes hitting it in
    /// `(t_min, t_max)` (unused lanes included: the caller masks them) and, lane per ray, t
    /// and the barycentrics of vertices 1 and 2.
    ///
    /// # Safety
    /// The CPU must support AVX2, and `lane < TRIANGLE4_LANES`.
    #[inline(always)]
    pub unsafe fn intersect(
        &self,
        p: &Triangle4,
        lane: usize,
        t_max: __m256,
    ) -> (u32, [f32; RAYS], [f32; RAYS], [f32; RAYS]) {
        debug_assert!(lane < TRIANGLE4_LANES);
        // No closures here: they would be compiled apart from this AVX2 code and call each
        // intrinsic as a function; `#[inline(always)]` helpers are inlined into it.
        let (ax, ay, az) = self.shear(p, 0, lane);
        let (bx, by, bz) = self.shear(p, 1, lane);
        let (cx, cy, cz) = self.shear(p, 2, lane);
        let mut u = _mm256_sub_ps(_mm256_mul_ps(cx, by), _mm256_mul_ps(cy, bx));
        let mut v = _mm256_sub_ps(_mm256_mul_ps(ax, cy), _mm256_mul_ps(ay, cx));
        let mut w = _mm256_sub_ps(_mm256_mul_ps(bx, ay), _mm256_mul_ps(by, ax));
        let zero = _mm256_setzero_ps();
        let none = (0, [0.0; RAYS], [0.0; RAYS], [0.0; RAYS]);
        // As in Triangle4: same signs with zeros counting as either, exit, then the exact redo.
        let mut inside = same_sign(u, v, w);
        if _mm256_movemask_ps(inside) == 0 {
            return none;
        }
        let on_edge = _mm256_or_ps(
            _mm256_or_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(u, zero),
                _mm256_cmp_ps::<_CMP_EQ_OQ>(v, zero),
            ),
            _mm256_cmp_ps::<_CMP_EQ_OQ>(w, zero),
        );
        if _mm256_movemask_ps(_mm256_and_ps(inside, on_edge)) != 0 {
            [u, v, w] = super::triangle4::redo_zero_edge_lanes([u, v, w], [ax, ay, bx, by, cx, cy]);
            inside = same_sign(u, v, w);
        }
        let det = _mm256_add_ps(_mm256_add_ps(u, v), w);
        let t_scaled = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(u, az), _mm256_mul_ps(v, bz)),
            _mm256_mul_ps(w, cz),
        );
        let t = _mm256_div_ps(t_scaled, det);
        let valid = _mm256_and_ps(
            inside,
            _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GT_OQ>(t, self.t_min),
                _mm256_cmp_ps::<_CMP_LT_OQ>(t, t_max),
            ),
        );
        let mask = _mm256_movemask_ps(valid) as u32;
        if mask == 0 {
            return none;
        }
        let mut ta = [0.0f32; RAYS];
        let mut ba = [0.0f32; RAYS];
        let mut ca = [0.0f32; RAYS];
        _mm256_storeu_ps(ta.as_mut_ptr(), t);
        _mm256_storeu_ps(ba.as_mut_ptr(), _mm256_div_ps(v, det));
        _mm256_storeu_ps(ca.as_mut_ptr(), _mm256_div_ps(w, det));
        (mask, ta, ba, ca)
    }
}

/// Lanes where u, v and w share a sign, a zero counting as either.
#[inline(always)]
unsafe fn same_sign(u: __m256, v: __m256, w: __m256) -> __m256 {
    let zero = _mm256_setzero_ps();
    _mm256_or_ps(
        _mm256_cmp_ps::<_CMP_GE_OQ>(_mm256_min_ps(_mm256_min_ps(u, v), w), zero),
        _mm256_cmp_ps::<_CMP_LE_OQ>(_mm256_max_ps(_mm256_max_ps(u, v), w), zero),
    )
}

/// Eight lanes from an array.
#[inline(always)]
pub(crate) unsafe fn load(x: &[f32; RAYS]) -> __m256 {
    _mm256_loadu_ps(x.as_ptr())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Triangle;
    use crate::math::Vec3;
    use crate::sampling::Pcg32;
    use crate::simd::Level;
    use crate::test_support::simd_level_runs;

    /// Each ray of `rays` against each triangle of `tris`, packet against scalar test.
    fn check(tris: &[[Vec3; 3]], rays: &[Ray]) {
        let tagged: Vec<([Vec3; 3], u32)> = tris.iter().map(|t| (*t, 0)).collect();
        for chunk in rays.chunks(RAYS) {
            // SAFETY: checked just below; the test is skipped without AVX2.
            let Some(tp) = (unsafe { TrianglePacket::new(chunk) }) else {
                continue;
            };
            for quad in tagged.chunks(TRIANGLE4_LANES) {
                let packet = Triangle4::pack(quad);
                for (lane, (verts, _)) in quad.iter().enumerate() {
                    let t_max = unsafe { load(&[f32::INFINITY; RAYS]) };
                    let (mask, t, u, v) = unsafe { tp.intersect(&packet, lane, t_max) };
                    for (r, ray) in chunk.iter().enumerate() {
                        let want = (Triangle { p: *verts }).intersect(
                            &TriangleRay::new(ray),
                            ray.t_min,
                            f32::INFINITY,
                        );
                        let got = (mask >> r & 1 == 1).then(|| (t[r], u[r], v[r]));
                        assert_eq!(got, want, "ray {r} lane {lane}");
                    }
                }
            }
        }
    }

    #[test]
    fn each_lane_is_the_single_ray_test_bit_for_bit() {
        if !simd_level_runs(Level::Avx2) {
            return;
        }
        let mut rng = Pcg32::new(3, 5);
        let mut p3 = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        // Random triangles; bundles of rays from one origin (the same shear axes).
        let tris: Vec<[Vec3; 3]> = (0..64).map(|_| [p3(), p3(), p3()]).collect();
        let mut rays = Vec::new();
        for _ in 0..200 {
            let (o, d) = (p3() * 3.0, p3());
            for k in 0..RAYS {
                rays.push(Ray::new(o, d + Vec3::splat(k as f32 * 1e-3)));
            }
        }
        check(&tris, &rays);
        // Edge functions that round to zero (see Triangle4's test of the same case): only the
        // exact f64 redo tells which of the two triangles the rays along -z hit.
        let pair = super::super::triangle4::zero_edge_pair();
        let down = super::super::triangle4::zero_edge_rays(RAYS);
        check(&pair, &down);
    }
}
