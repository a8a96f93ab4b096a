//! Four triangles in structure-of-arrays form, intersected at once with the watertight test
//! of Woop, Benthin and Wald (the same arithmetic as [`super::Triangle::intersect`], lane by
//! lane, so both agree bit for bit).

use super::triangle::Axis;
use super::TriangleRay;
use crate::math::Vec3;

/// Lanes per packet.
pub const TRIANGLE4_LANES: usize = 4;

/// A packet: `v[vertex][axis][lane]` and the triangle id of each lane (`u32::MAX` for padding
/// lanes, whose vertices are NaN so that they never hit).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub struct Triangle4 {
    /// Vertex coordinates.
    pub v: [[[f32; TRIANGLE4_LANES]; 3]; 3],
    /// Triangle ids.
    pub id: [u32; TRIANGLE4_LANES],
}

const _: () = assert!(std::mem::size_of::<Triangle4>() == 160);

impl Triangle4 {
    /// Packs up to four triangles (vertices and ids).
    pub fn pack(tris: &[([Vec3; 3], u32)]) -> Triangle4 {
        debug_assert!(tris.len() <= TRIANGLE4_LANES);
        let mut p = Triangle4 {
            v: [[[f32::NAN; TRIANGLE4_LANES]; 3]; 3],
            id: [u32::MAX; TRIANGLE4_LANES],
        };
        for (lane, (verts, id)) in tris.iter().enumerate() {
            for (k, vert) in verts.iter().enumerate() {
                for a in 0..3 {
                    p.v[k][a][lane] = vert[a];
                }
            }
            p.id[lane] = *id;
        }
        p
    }

    /// Nearest hit among the four in `(t_min, t_max)`: (lane, t, u, v) with barycentrics of
    /// vertices 1 and 2. SSE2 on x86-64 (every such CPU has it), scalar elsewhere.
    #[inline(always)]
    pub fn intersect(
        &self,
        r: &TriangleRay,
        t_min: f32,
        t_max: f32,
    ) -> Option<(usize, f32, f32, f32)> {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: SSE2 is part of the x86-64 baseline.
            unsafe { sse::intersect(self, r, t_min, t_max) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.intersect_portable(r, t_min, t_max)
    }

    /// The scalar version of [`Triangle4::intersect`], lane by lane.
    #[inline(always)]
    pub fn intersect_portable(
        &self,
        r: &TriangleRay,
        t_min: f32,
        t_max: f32,
    ) -> Option<(usize, f32, f32, f32)> {
        let (kx, ky, kz) = (r.kx, r.ky, r.kz);
        let [ox, oy, oz] = r.origin_k;
        let (ax, ay, az) = shear(&self.v[0], (kx, ky, kz), (ox, oy, oz), r);
        let (bx, by, bz) = shear(&self.v[1], (kx, ky, kz), (ox, oy, oz), r);
        let (cx, cy, cz) = shear(&self.v[2], (kx, ky, kz), (ox, oy, oz), r);
        let mut u = [0.0f32; TRIANGLE4_LANES];
        let mut v = [0.0f32; TRIANGLE4_LANES];
        let mut w = [0.0f32; TRIANGLE4_LANES];
        let mut on_edge = false;
        for l in 0..TRIANGLE4_LANES {
            u[l] = cx[l] * by[l] - cy[l] * bx[l];
            v[l] = ax[l] * cy[l] - ay[l] * cx[l];
            w[l] = bx[l] * ay[l] - by[l] * ax[l];
            on_edge |= u[l] == 0.0 || v[l] == 0.0 || w[l] == 0.0;
        }
        if on_edge {
            let mut uvw = [u, v, w];
            redo_zero_edges(&mut uvw, [ax, ay, bx, by, cx, cy]);
            [u, v, w] = uvw;
        }
        let mut best: Option<(usize, f32, f32, f32)> = None;
        let mut t_best = t_max;
        for l in 0..TRIANGLE4_LANES {
            let inside = (u[l] >= 0.0 && v[l] >= 0.0 && w[l] >= 0.0)
                || (u[l] <= 0.0 && v[l] <= 0.0 && w[l] <= 0.0);
            let det = u[l] + v[l] + w[l];
            let t = (u[l] * az[l] + v[l] * bz[l] + w[l] * cz[l]) / det;
            if inside && det != 0.0 && t > t_min && t < t_best {
                t_best = t;
                best = Some((l, t, v[l] / det, w[l] / det));
            }
        }
        best
    }
}

/// a b - c d in f64, rounded once.
fn cross_f64(a: f32, b: f32, c: f32, d: f32) -> f32 {
    (a as f64 * b as f64 - c as f64 * d as f64) as f32
}

/// Redoes in f64 the edge functions `[u, v, w]` of every lane where one of them is exactly
/// zero in f32, from the sheared vertices `[ax, ay, bx, by, cx, cy]`, so that their signs are
/// exact. Rare (a ray through an edge or a vertex, or products that cancel); shared by every
/// version of the test, whatever its lanes hold.
#[cold]
pub(super) fn redo_zero_edges<const N: usize>(
    uvw: &mut [[f32; N]; 3],
    [ax, ay, bx, by, cx, cy]: [[f32; N]; 6],
) {
    let [u, v, w] = uvw;
    for l in 0..N {
        if u[l] == 0.0 || v[l] == 0.0 || w[l] == 0.0 {
            u[l] = cross_f64(cx[l], by[l], cy[l], bx[l]);
            v[l] = cross_f64(ax[l], cy[l], ay[l], cx[l]);
            w[l] = cross_f64(bx[l], ay[l], by[l], ax[l]);
        }
    }
}

/// Vertex `k` of all lanes translated to the ray origin and sheared so the ray runs along +z.
#[inline(always)]
fn shear(
    p: &[[f32; TRIANGLE4_LANES]; 3],
    (kx, ky, kz): (Axis, Axis, Axis),
    (ox, oy, oz): (f32, f32, f32),
    r: &TriangleRay,
) -> (
    [f32; TRIANGLE4_LANES],
    [f32; TRIANGLE4_LANES],
    [f32; TRIANGLE4_LANES],
) {
    let (px, py, pz) = (&p[kx.index()], &p[ky.index()], &p[kz.index()]);
    let mut x = [0.0f32; TRIANGLE4_LANES];
    let mut y = [0.0f32; TRIANGLE4_LANES];
    let mut z = [0.0f32; TRIANGLE4_LANES];
    for l in 0..TRIANGLE4_LANES {
        let az = pz[l] - oz;
        x[l] = (px[l] - ox) - r.sx * az;
        y[l] = (py[l] - oy) - r.sy * az;
        z[l] = r.sz * az;
    }
    (x, y, z)
}

/// A SIMD register of `N` f32 lanes, moved to and from an array: what the rare exact redo of
/// zero edge functions needs from each version of the test.
#[cfg(target_arch = "x86_64")]
pub(super) trait LaneArray<const N: usize>: Copy {
    /// The lanes as an array.
    ///
    /// # Safety
    /// The CPU must support the register's instruction set.
    unsafe fn to_array(self) -> [f32; N];
    /// A register of the array's lanes.
    ///
    /// # Safety
    /// As for [`LaneArray::to_array`].
    unsafe fn from_array(a: &[f32; N]) -> Self;
}

#[cfg(target_arch = "x86_64")]
macro_rules! lane_array {
    ($reg:ty, $n:literal, $store:ident, $load:ident) => {
        impl LaneArray<$n> for $reg {
            #[inline(always)]
            unsafe fn to_array(self) -> [f32; $n] {
                let mut a = [0.0f32; $n];
                std::arch::x86_64::$store(a.as_mut_ptr(), self);
                a
            }
            #[inline(always)]
            unsafe fn from_array(a: &[f32; $n]) -> Self {
                std::arch::x86_64::$load(a.as_ptr())
            }
        }
    };
}
#[cfg(target_arch = "x86_64")]
lane_array!(std::arch::x86_64::__m128, 4, _mm_storeu_ps, _mm_loadu_ps);
#[cfg(target_arch = "x86_64")]
lane_array!(
    std::arch::x86_64::__m256,
    8,
    _mm256_storeu_ps,
    _mm256_loadu_ps
);
#[cfg(target_arch = "x86_64")]
lane_array!(
    std::arch::x86_64::__m512,
    16,
    _mm512_storeu_ps,
    _mm512_loadu_ps
);

/// [`redo_zero_edges`] on registers: the edge functions `[u, v, w]`, exact in every lane where
/// one was zero, from the sheared vertices `[ax, ay, bx, by, cx, cy]`.
///
/// # Safety
/// The CPU must support the registers' instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(never)]
#[cold]
pub(super) unsafe fn redo_zero_edge_lanes<L: LaneArray<N>, const N: usize>(
    [u, v, w]: [L; 3],
    [ax, ay, bx, by, cx, cy]: [L; 6],
) -> [L; 3] {
    let mut uvw = [u.to_array(), v.to_array(), w.to_array()];
    let sheared = [
        ax.to_array(),
        ay.to_array(),
        bx.to_array(),
        by.to_array(),
        cx.to_array(),
        cy.to_array(),
    ];
    redo_zero_edges(&mut uvw, sheared);
    [
        L::from_array(&uvw[0]),
        L::from_array(&uvw[1]),
        L::from_array(&uvw[2]),
    ]
}

/// Test case of edge functions that round to zero: two triangles (`near`, `across`) sharing
/// the edge B-C, which passes 1e-14 beside the rays of [`zero_edge_rays`], on the far side of
/// A. In f32 its edge function rounds to exactly 0 (which alone would count as inside); in
/// f64 it is negative, so only `across` is hit.
#[cfg(test)]
pub(crate) fn zero_edge_pair() -> [[Vec3; 3]; 2] {
    let e = f32::EPSILON; // 2^-23
    let b = Vec3::new(-(1.0 + e), -1.0, 0.0);
    let c = Vec3::new(1.0 + 2.0 * e, 1.0 + e, 0.0);
    [
        [Vec3::new(-1.0, 1.0, 0.0), b, c],
        [Vec3::new(1.0, -1.0, 0.0), c, b],
    ]
}

/// `n` rays along -z down the z axis (the test's sheared (x, y) are then the world (y, x)),
/// for [`zero_edge_pair`].
#[cfg(test)]
pub(crate) fn zero_edge_rays(n: usize) -> Vec<crate::math::Ray> {
    (0..n)
        .map(|k| {
            crate::math::Ray::new(
                Vec3::new(0.0, 0.0, 1.0 + k as f32),
                Vec3::new(0.0, 0.0, -1.0),
            )
        })
        .collect()
}

#[cfg(target_arch = "x86_64")]
mod sse {
    use super::{redo_zero_edge_lanes, Axis, Triangle4, TriangleRay, TRIANGLE4_LANES};
    use std::arch::x86_64::*;

    /// The watertight test on four lanes with SSE2; the same operations in the same order as
    /// the scalar version, so results are identical.
    #[inline(always)]
    pub unsafe fn intersect(
        p: &Triangle4,
        r: &TriangleRay,
        t_min: f32,
        t_max: f32,
    ) -> Option<(usize, f32, f32, f32)> {
        let (kx, ky, kz) = (r.kx, r.ky, r.kz);
        let [ox, oy, oz] = r.origin_k.map(|x| _mm_set1_ps(x));
        let (sx, sy, sz) = (_mm_set1_ps(r.sx), _mm_set1_ps(r.sy), _mm_set1_ps(r.sz));
        // Packets are 16-byte aligned and every lane array is 16 bytes.
        let load = |k: usize, a: Axis| _mm_load_ps(p.v[k][a.index()].as_ptr());
        let shear = |k: usize| {
            let az = _mm_sub_ps(load(k, kz), oz);
            let x = _mm_sub_ps(_mm_sub_ps(load(k, kx), ox), _mm_mul_ps(sx, az));
            let y = _mm_sub_ps(_mm_sub_ps(load(k, ky), oy), _mm_mul_ps(sy, az));
            (x, y, _mm_mul_ps(sz, az))
        };
        let (ax, ay, az) = shear(0);
        let (bx, by, bz) = shear(1);
        let (cx, cy, cz) = shear(2);
        let mut u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
        let mut v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
        let mut w = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
        let zero = _mm_setzero_ps();
        // Same signs in all three edge functions, with a zero counting as either sign: a
        // superset of the lanes the exact test accepts, since the f64 redo below only replaces
        // zeros. Most packets a ray reaches miss in every lane and stop here, before the
        // zero check and the division. (NaN lanes may pass; their t is NaN and fails below.)
        let same_sign = |u: __m128, v: __m128, w: __m128| {
            _mm_or_ps(
                _mm_cmpge_ps(_mm_min_ps(_mm_min_ps(u, v), w), zero),
                _mm_cmple_ps(_mm_max_ps(_mm_max_ps(u, v), w), zero),
            )
        };
        let mut inside = same_sign(u, v, w);
        if _mm_movemask_ps(inside) == 0 {
            return None;
        }
        let on_edge = _mm_or_ps(
            _mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)),
            _mm_cmpeq_ps(w, zero),
        );
        if _mm_movemask_ps(_mm_and_ps(inside, on_edge)) != 0 {
            // Rare: redo the edge functions of those lanes in f64 so their signs are exact.
            [u, v, w] = redo_zero_edge_lanes([u, v, w], [ax, ay, bx, by, cx, cy]);
            inside = same_sign(u, v, w);
        }
        // det = 0 only when u = v = w = 0 (they share a sign), and then t is NaN and fails
        // the range test below, as the scalar version's `det != 0` would reject it.
        let det = _mm_add_ps(_mm_add_ps(u, v), w);
        let t_scaled = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(u, az), _mm_mul_ps(v, bz)),
            _mm_mul_ps(w, cz),
        );
        let t = _mm_div_ps(t_scaled, det);
        let valid = _mm_and_ps(
            inside,
            _mm_and_ps(
                _mm_cmpgt_ps(t, _mm_set1_ps(t_min)),
                _mm_cmplt_ps(t, _mm_set1_ps(t_max)),
            ),
        );
        let mut mask = _mm_movemask_ps(valid) as u32;
        if mask == 0 {
            return None;
        }
        let mut ts = [0.0f32; TRIANGLE4_LANES];
        _mm_storeu_ps(ts.as_mut_ptr(), t);
        // Nearest valid lane; ties go to the lowest lane, as in the scalar loop.
        let mut lane = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        while mask != 0 {
            let l = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if ts[l] < ts[lane] {
                lane = l;
            }
        }
        let mut va = [0.0f32; TRIANGLE4_LANES];
        let mut wa = [0.0f32; TRIANGLE4_LANES];
        let mut da = [0.0f32; TRIANGLE4_LANES];
        _mm_storeu_ps(va.as_mut_ptr(), v);
        _mm_storeu_ps(wa.as_mut_ptr(), w);
        _mm_storeu_ps(da.as_mut_ptr(), det);
        Some((lane, ts[lane], va[lane] / da[lane], wa[lane] / da[lane]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Triangle;
    use crate::math::Ray;
    use crate::sampling::Pcg32;

    #[test]
    fn packet_agrees_with_the_scalar_test_bit_for_bit() {
        let mut rng = Pcg32::new(1, 1);
        let mut p3 = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        for _ in 0..2000 {
            let tris: Vec<([Vec3; 3], u32)> = (0..3).map(|i| ([p3(), p3(), p3()], i)).collect();
            let packet = Triangle4::pack(&tris);
            let ray = Ray::new(p3() * 3.0, p3());
            let pre = TriangleRay::new(&ray);
            let mut want: Option<(usize, f32, f32, f32)> = None;
            for (l, (v, _)) in tris.iter().enumerate() {
                if let Some((t, u, vv)) = (Triangle { p: *v }).intersect(&pre, 0.0, f32::INFINITY) {
                    if want.is_none_or(|w| t < w.1) {
                        want = Some((l, t, u, vv));
                    }
                }
            }
            assert_eq!(packet.intersect(&pre, 0.0, f32::INFINITY), want);
            assert_eq!(packet.intersect_portable(&pre, 0.0, f32::INFINITY), want);
        }
    }

    #[test]
    fn packet_agrees_on_shared_edges_and_vertices() {
        // A 4x4 grid of unit squares, two triangles each, with rays through vertices, edge
        // midpoints and cell centres: the edge functions there are exactly zero, which the
        // SSE kernel resolves after its early exit, so both paths must still agree bit for bit
        // and no ray may slip through the grid.
        let mut tris = Vec::new();
        for i in 0..4 {
            for j in 0..4 {
                let (x, y) = (i as f32, j as f32);
                let p = |dx: f32, dy: f32| Vec3::new(x + dx, y + dy, 0.0);
                tris.push([p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0)]);
                tris.push([p(0.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)]);
            }
        }
        let tagged: Vec<([Vec3; 3], u32)> = tris
            .iter()
            .enumerate()
            .map(|(i, t)| (*t, i as u32))
            .collect();
        let packets: Vec<Triangle4> = tagged
            .chunks(TRIANGLE4_LANES)
            .map(Triangle4::pack)
            .collect();
        for dir in [
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.25, 0.125, -1.0),
            Vec3::new(-0.5, 0.0, -1.0),
        ] {
            for a in 1..16 {
                for b in 1..16 {
                    let target = Vec3::new(a as f32 * 0.25, b as f32 * 0.25, 0.0);
                    let ray = Ray::new(target - dir * 2.0, dir);
                    let pre = TriangleRay::new(&ray);
                    let mut want: Option<(u32, f32, f32, f32)> = None;
                    for (i, v) in tris.iter().enumerate() {
                        let hit = (Triangle { p: *v }).intersect(&pre, 0.0, f32::INFINITY);
                        if let Some((t, u, vv)) = hit {
                            if want.is_none_or(|w| t < w.1) {
                                want = Some((i as u32, t, u, vv));
                            }
                        }
                    }
                    let mut got: Option<(u32, f32, f32, f32)> = None;
                    for p in &packets {
                        let t_max = got.map_or(f32::INFINITY, |g| g.1);
                        if let Some((lane, t, u, v)) = p.intersect(&pre, 0.0, t_max) {
                            assert_eq!(
                                Some((lane, t, u, v)),
                                p.intersect_portable(&pre, 0.0, t_max)
                            );
                            got = Some((p.id[lane], t, u, v));
                        }
                    }
                    assert!(want.is_some(), "ray to {target} slipped through the grid");
                    assert_eq!(got, want, "ray to {target} along {dir}");
                }
            }
        }
    }

    #[test]
    fn packet_redoes_edge_functions_that_round_to_zero() {
        // The edge B-C passes 1e-14 beside the ray, on the far side of A: in f32 its edge
        // function rounds to exactly 0 (which alone would count as inside), in f64 it is
        // negative. Only the neighbour across B-C is hit, by both the scalar test and the
        // packet (whose redo runs after its early exit).
        let [near, across] = zero_edge_pair();
        let ray = zero_edge_rays(1)[0];
        let pre = TriangleRay::new(&ray);
        let scalar = |p: [Vec3; 3]| (Triangle { p }).intersect(&pre, 0.0, f32::INFINITY);
        assert!(scalar(near).is_none());
        assert!(scalar(across).is_some());
        for tris in [
            vec![(near, 0)],
            vec![(near, 0), (across, 1)],
            vec![(across, 1), (near, 0)],
        ] {
            let packet = Triangle4::pack(&tris);
            let got = packet.intersect(&pre, 0.0, f32::INFINITY);
            assert_eq!(got, packet.intersect_portable(&pre, 0.0, f32::INFINITY));
            assert_eq!(got.map(|g| packet.id[g.0]), (tris.len() == 2).then_some(1));
        }
    }

    #[test]
    fn padding_lanes_never_hit() {
        let packet = Triangle4::pack(&[]);
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        assert!(packet
            .intersect(&TriangleRay::new(&ray), 0.0, f32::INFINITY)
            .is_none());
    }
}
