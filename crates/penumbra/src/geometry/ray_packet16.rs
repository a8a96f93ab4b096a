//! Sixteen rays against every triangle of a small mesh, one ray per AVX-512 lane: the
//! watertight test of [`super::Triangle4`] (and of [`super::ray_packet`]) with the best hit
//! of each ray kept in registers. Every lane does the same operations in the same order on
//! the same values as the single-ray test, so each ray's t, u and v are bit for bit those
//! it would get alone; of several triangles at exactly the same t, the first in packet order
//! is kept.
//!
//! Why a mesh's every triangle and not its tree: a packet of incoherent rays visits nearly
//! every leaf of a tree of a few dozen triangles anyway, and sixteen lanes without the
//! tree's node tests and lane bookkeeping trace such a mesh several times faster than one ray
//! at a time (docs/benchmarks.md).

use super::small_mesh::{SmallMesh, SMALL_MESH_MAX_VERTICES};
use super::triangle::Axis;
use super::triangle4::redo_zero_edge_lanes;
use super::{Hit, TriangleRay};
use crate::math::Ray;
use std::arch::x86_64::*;
use std::mem::MaybeUninit;

/// Rays per packet (AVX-512 lanes).
pub const RAYS16: usize = 16;

/// The triangle-test constants of up to sixteen rays that share their shear axes.
pub struct RayPacket16 {
    kx: Axis,
    ky: Axis,
    kz: Axis,
    /// Origins in shear order and sheared direction terms: a lane per ray.
    o: [__m512; 3],
    s: [__m512; 3],
    t_min: __m512,
    t_max: __m512,
    /// Lanes holding a ray.
    active: u16,
}

impl RayPacket16 {
    #[cfg(test)]
    /// The packet of `rays[i]` for each `i` of `idx` (1 to 16 of them), or `None` when their
    /// shear axes differ.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn gather(rays: &[Ray], idx: &[usize]) -> Option<RayPacket16> {
        debug_assert!((1..=RAYS16).contains(&idx.len()));
        let class = shear_class(&rays[idx[0]]);
        if idx.iter().any(|&i| shear_class(&rays[i]) != class) {
            return None;
        }
        Some(Self::gather_class(rays, idx))
    }

    /// [`RayPacket16::gather`] of rays known to share their shear axes (the class of
    /// [`shear_class`]), unchecked.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn gather_class(rays: &[Ray], idx: &[usize]) -> RayPacket16 {
        debug_assert!((1..=RAYS16).contains(&idx.len()));
        let first = TriangleRay::new(&rays[idx[0]]);
        let (kx, ky, kz) = (first.kx, first.ky, first.kz);
        let (x, y, z) = (kx.index(), ky.index(), kz.index());
        // Unused lanes: a ray along the shear axis from the origin, never reported.
        let mut o = [[0.0f32; RAYS16]; 3];
        let mut d = [[0.0f32; RAYS16], [0.0; RAYS16], [1.0; RAYS16]];
        let mut range = [[0.0f32; RAYS16]; 2];
        for (l, &i) in idx.iter().enumerate() {
            let ray = &rays[i];
            debug_assert_eq!(shear_class(ray), shear_class(&rays[idx[0]]));
            let (org, dir) = (ray.origin.to_array(), ray.dir.to_array());
            o[0][l] = org[x];
            o[1][l] = org[y];
            o[2][l] = org[z];
            d[0][l] = dir[x];
            d[1][l] = dir[y];
            d[2][l] = dir[z];
            range[0][l] = ray.t_min;
            range[1][l] = ray.t_max;
        }
        // The single-ray constants, d[kx] / d[kz], d[ky] / d[kz] and 1 / d[kz], sixteen at a
        // time: IEEE division rounds the same in every lane as in scalar code.
        let dz = load(&d[2]);
        RayPacket16 {
            kx,
            ky,
            kz,
            o: [load(&o[0]), load(&o[1]), load(&o[2])],
            s: [
                _mm512_div_ps(load(&d[0]), dz),
                _mm512_div_ps(load(&d[1]), dz),
                _mm512_div_ps(_mm512_set1_ps(1.0), dz),
            ],
            t_min: load(&range[0]),
            t_max: load(&range[1]),
            active: ((1u32 << idx.len()) - 1) as u16,
        }
    }

    /// Vertex `j` of `mesh` relative to each ray's origin, sheared so the ray runs along +z.
    #[inline(always)]
    unsafe fn shear(&self, mesh: &SmallMesh, j: usize) -> [__m512; 3] {
        // `j` is below the vertex count, and axes are `Axis` (below 3).
        let at = |axis: Axis| _mm512_set1_ps(*mesh.v.get_unchecked(axis.index()).get_unchecked(j));
        let (px, py, pz) = (at(self.kx), at(self.ky), at(self.kz));
        let az = _mm512_sub_ps(pz, self.o[2]);
        let x = _mm512_sub_ps(_mm512_sub_ps(px, self.o[0]), _mm512_mul_ps(self.s[0], az));
        let y = _mm512_sub_ps(_mm512_sub_ps(py, self.o[1]), _mm512_mul_ps(self.s[1], az));
        [x, y, _mm512_mul_ps(self.s[2], az)]
    }

    /// Each ray's nearest hit among all triangles of `mesh` in its `(t_min, t_max)`, or
    /// with `any` some hit (the search ends once every ray has one). Each distinct vertex is
    /// sheared once, then each triangle tested from its sheared vertices.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn nearest_in(&self, mesh: &SmallMesh, any: bool) -> [Option<Hit>; RAYS16] {
        let mut sheared = [MaybeUninit::<[__m512; 3]>::uninit(); SMALL_MESH_MAX_VERTICES];
        let n = mesh.vertex_count().min(SMALL_MESH_MAX_VERTICES);
        for (j, slot) in sheared[..n].iter_mut().enumerate() {
            slot.write(self.shear(mesh, j));
        }
        // Indices below `n` by construction of `SmallMesh`; those slots were written above.
        let vertex = |i: u8| sheared.get_unchecked(i as usize).assume_init_ref();
        let zero = _mm512_setzero_ps();
        let mut best_t = self.t_max;
        let (mut best_v, mut best_w, mut best_det) = (zero, zero, _mm512_set1_ps(1.0));
        let mut best_id = _mm512_set1_epi32(-1);
        let mut found: u16 = 0;
        for &(corners, id) in &mesh.tris {
            let [ax, ay, az] = *vertex(corners[0]);
            let [bx, by, bz] = *vertex(corners[1]);
            let [cx, cy, cz] = *vertex(corners[2]);
            let mut u = _mm512_sub_ps(_mm512_mul_ps(cx, by), _mm512_mul_ps(cy, bx));
            let mut v = _mm512_sub_ps(_mm512_mul_ps(ax, cy), _mm512_mul_ps(ay, cx));
            let mut w = _mm512_sub_ps(_mm512_mul_ps(bx, ay), _mm512_mul_ps(by, ax));
            let (mut inside, on_edge) = edge_signs(u, v, w);
            // Rare (a ray through an edge or vertex in f32): the exact redo of the
            // single-ray test.
            if on_edge & self.active != 0 {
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
            let hit = _mm512_mask_cmp_ps_mask::<_CMP_GT_OQ>(inside & self.active, t, self.t_min);
            let hit = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(hit, t, best_t);
            best_t = _mm512_mask_mov_ps(best_t, hit, t);
            best_v = _mm512_mask_mov_ps(best_v, hit, v);
            best_w = _mm512_mask_mov_ps(best_w, hit, w);
            best_det = _mm512_mask_mov_ps(best_det, hit, det);
            best_id = _mm512_mask_mov_epi32(best_id, hit, _mm512_set1_epi32(id as i32));
            found |= hit;
            if any && found == self.active {
                break;
            }
        }
        // The barycentrics of vertices 1 and 2, divided out once: the same quotients as the
        // single-ray test's.
        let t = arr(best_t);
        let b = arr(_mm512_div_ps(best_v, best_det));
        let c = arr(_mm512_div_ps(best_w, best_det));
        let mut ids = [0i32; RAYS16];
        _mm512_storeu_si512(ids.as_mut_ptr() as *mut __m512i, best_id);
        let mut out = [None; RAYS16];
        for (r, slot) in out.iter_mut().enumerate() {
            if found >> r & 1 == 1 {
                *slot = Some(Hit {
                    t: t[r],
                    prim: ids[r] as u32,
                    u: b[r],
                    v: c[r],
                });
            }
        }
        out
    }
}

/// The shear axes of `ray`'s watertight test as one of six classes (dominant axis and the
/// sign of that component): rays of a class share a packet.
#[inline(always)]
pub fn shear_class(ray: &Ray) -> u8 {
    let d = ray.dir.to_array();
    let k = super::triangle::dominant_axis(d);
    (2 * k + (d[k] < 0.0) as usize) as u8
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

/// The lanes of `x`.
#[inline(always)]
unsafe fn arr(x: __m512) -> [f32; RAYS16] {
    let mut a = [0.0f32; RAYS16];
    _mm512_storeu_ps(a.as_mut_ptr(), x);
    a
}

/// Sixteen lanes from an array.
#[inline(always)]
unsafe fn load(x: &[f32; RAYS16]) -> __m512 {
    _mm512_loadu_ps(x.as_ptr())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::triangle4::{Triangle4, LANES};
    use crate::geometry::Triangle;
    use crate::math::Vec3;
    use crate::sampling::Pcg32;

    /// The packet's answers against the single-ray test over the same triangles in order:
    /// the first nearest hit, bit for bit.
    fn check(tris: &[[Vec3; 3]], rays: &[Ray], any: bool) {
        let tagged: Vec<([Vec3; 3], u32)> = tris.iter().zip(0..).map(|(t, i)| (*t, i)).collect();
        let packets: Vec<Triangle4> = tagged.chunks(LANES).map(Triangle4::pack).collect();
        let mesh = SmallMesh::new(&packets).unwrap();
        for chunk in rays.chunks(RAYS16) {
            // SAFETY: the tests below are skipped without AVX-512F.
            let idx: Vec<usize> = (0..chunk.len()).collect();
            let Some(p) = (unsafe { RayPacket16::gather(chunk, &idx) }) else {
                continue;
            };
            let got = unsafe { p.nearest_in(&mesh, any) };
            for (r, ray) in chunk.iter().enumerate() {
                let tr = TriangleRay::new(ray);
                let mut want: Option<Hit> = None;
                for (verts, id) in &tagged {
                    let t_max = want.map_or(ray.t_max, |h| h.t);
                    if let Some((t, u, v)) =
                        (Triangle { p: *verts }).intersect(&tr, ray.t_min, t_max)
                    {
                        want = Some(Hit { t, prim: *id, u, v });
                    }
                }
                if any {
                    assert_eq!(got[r].is_some(), want.is_some(), "ray {r}");
                } else {
                    assert_eq!(got[r], want, "ray {r}");
                }
            }
        }
    }

    fn avx512() -> bool {
        let has = std::is_x86_feature_detected!("avx512f");
        if !has {
            eprintln!("skipped: no AVX-512F on this CPU");
        }
        has
    }

    #[test]
    fn each_lane_is_the_single_ray_test_bit_for_bit() {
        if !avx512() {
            return;
        }
        let mut rng = Pcg32::new(7, 11);
        let mut p3 = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        let tris: Vec<[Vec3; 3]> = (0..38).map(|_| [p3(), p3(), p3()]).collect();
        // Bundles from one origin with nearby directions (one shear class), some limited
        // in range, some starting late.
        let mut rays = Vec::new();
        for b in 0..300 {
            let (o, d) = (p3() * 3.0, p3());
            for k in 0..RAYS16 {
                let mut r = Ray::new(o, d + Vec3::splat(k as f32 * 1e-3));
                if b % 3 == 1 {
                    r.t_max = 2.0;
                }
                if b % 5 == 2 {
                    r.t_min = 1.0;
                }
                rays.push(r);
            }
        }
        check(&tris, &rays, false);
        check(&tris, &rays, true);
        // Partial packets.
        check(&tris, &rays[..5], false);
    }

    #[test]
    fn triangles_sharing_vertices_get_the_single_ray_answers() {
        if !avx512() {
            return;
        }
        // A closed cube (twelve triangles over eight corners) seen from inside, some rays
        // aimed exactly at its corners and edges, where triangles meet.
        let c = |i: u32| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2 & 1) as f32);
        let faces = [
            [0, 1, 3, 2],
            [4, 6, 7, 5],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 5, 7, 3],
        ];
        let tris: Vec<[Vec3; 3]> = faces
            .iter()
            .flat_map(|f| [[c(f[0]), c(f[1]), c(f[2])], [c(f[0]), c(f[2]), c(f[3])]])
            .collect();
        let mut rng = Pcg32::new(3, 5);
        let mut rays = Vec::new();
        for k in 0..400 {
            let o = Vec3::splat(0.5)
                + (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5) * 0.2;
            let target = if k % 2 == 0 {
                c(k % 8)
            } else {
                (c(k % 8) + c((k + 1) % 8)) * 0.5
            };
            rays.push(Ray::new(o, target - o));
        }
        // One shear class per packet.
        rays.sort_by_key(shear_class);
        let mesh = SmallMesh::new(&[Triangle4::pack(&[])]).unwrap();
        assert_eq!(mesh.vertex_count(), 0);
        check(&tris, &rays, false);
        check(&tris, &rays, true);
    }

    #[test]
    fn zero_edges_are_redone_exactly() {
        if !avx512() {
            return;
        }
        // Edge functions that round to zero: only the exact f64 redo tells which of the two
        // triangles the rays along -z hit.
        let pair = super::super::triangle4::zero_edge_pair();
        let down = super::super::triangle4::zero_edge_rays(RAYS16);
        check(&pair, &down, false);
    }

    #[test]
    fn rays_of_different_shear_axes_make_no_packet() {
        if !avx512() {
            return;
        }
        let rays = [Ray::new(Vec3::ZERO, Vec3::X), Ray::new(Vec3::ZERO, Vec3::Y)];
        assert!(unsafe { RayPacket16::gather(&rays, &[0, 1]) }.is_none());
    }
}
