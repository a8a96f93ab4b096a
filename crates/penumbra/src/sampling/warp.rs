//! Warps from the unit square to directions, with their densities (pbrt-v4, ch. A.5).

use crate::math::lanes::{F32s, F32S_LANES};
use crate::math::{orthonormal_basis, Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

/// `local` (z up) expressed in the frame around unit `n`. Lane twin: `to_world` in
/// `integrator/path/lanes/vertex.rs`.
#[inline]
pub fn to_world(n: Vec3, local: Vec3) -> Vec3 {
    let (t, b) = orthonormal_basis(n);
    t * local.x + b * local.y + n * local.z
}

/// `(cos 2 pi u, sin 2 pi u)`: the point a fraction `u` of a turn round the unit circle
/// (every warp's azimuth). Own polynomials rather than the platform's `sin`/`cos` (not
/// correctly rounded, so free to differ between libms and their CPU variants: glibc picks
/// its `sincosf` by CPU features), so that images are the same bit for bit everywhere; and
/// cheaper: `u` (from -1/8 to a few turns) is reduced to the nearest quarter turn
/// (exactly) plus an angle within 45 degrees, where Taylor series to degree 9 and 10 are
/// within 2e-9 (the result, rounded in f32, within 2e-7; tested).
#[inline]
pub fn circle(u: f32) -> Vec2 {
    let x = 4.0 * u;
    // The nearest quarter (a conversion: `round` is a libm call on baseline x86-64).
    let q = (x + 0.5) as i32;
    // Exact: |x - q| <= 1/2 and q is within a factor 2 of x (or 0).
    let f = x - q as f32;
    let f2 = f * f;
    // sin(f pi/2) and cos(f pi/2), coefficients (pi/2)^k / k! with their signs.
    let s = f
        * (1.570_796_4
            + f2 * (-0.645_964_1
                + f2 * (0.079_692_63 + f2 * (-0.004_681_754 + f2 * 1.604_411_8e-4))));
    let c = 1.0
        + f2 * (-1.233_700_6
            + f2 * (0.253_669_5
                + f2 * (-0.020_863_48 + f2 * (9.192_602_7e-4 + f2 * -2.520_204_2e-5))));
    // Rotate by q quarter turns: (c, s), (-s, c), (-c, -s), (s, -c) for q mod 4 = 0..3,
    // chosen with bit operations, as a branch on a random quadrant is mispredicted.
    let q = q as u32;
    let swap = 0u32.wrapping_sub(q & 1);
    let (c, s) = (c.to_bits(), s.to_bits());
    let x = (c & !swap) | (s & swap);
    let y = (s & !swap) | (c & swap);
    Vec2::new(
        f32::from_bits(x ^ ((q.wrapping_add(1) & 2) << 30)),
        f32::from_bits(y ^ ((q & 2) << 30)),
    )
}

/// [`circle`] of each of sixteen lanes (the scalar function, which is branch-free, on each
/// lane): (cos, sin).
#[inline(always)]
pub(crate) fn circle_lanes(u: F32s) -> (F32s, F32s) {
    let mut c = F32s::splat(0.0);
    let mut s = F32s::splat(0.0);
    for k in 0..F32S_LANES {
        let v = circle(u.0[k]);
        c.0[k] = v.x;
        s.0[k] = v.y;
    }
    (c, s)
}

/// Uniform on the hemisphere around +z; density 1 / (2 pi).
#[inline]
pub fn uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let c = circle(u.y);
    Vec3::new(r * c.x, r * c.y, z)
}

/// Uniform on the unit disk, by Shirley and Chiu's concentric map (strata stay compact).
#[inline]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = u * 2.0 - Vec2::ONE;
    if o == Vec2::ZERO {
        return Vec2::ZERO;
    }
    // The angle, in turns: pi/4 (y/x) or pi/2 - pi/4 (x/y).
    let (r, turns) = if o.x.abs() > o.y.abs() {
        (o.x, 0.125 * (o.y / o.x))
    } else {
        (o.y, 0.25 - 0.125 * (o.x / o.y))
    };
    circle(turns) * r
}

/// [`concentric_disk`] of sixteen lanes, bit for bit, without its branch (a random
/// point's octant is mispredicted half the time): both cases are computed and one selected.
#[inline(always)]
pub(crate) fn concentric_disk_lanes(u: [F32s; 2]) -> (F32s, F32s) {
    let (ox, oy) = (u[0] * 2.0 - 1.0, u[1] * 2.0 - 1.0);
    let x_major = ox.map(f32::abs).gt(oy.map(f32::abs));
    let r = x_major.select(ox, oy);
    let turns = x_major.select(0.125 * (oy / ox), 0.25 - 0.125 * (ox / oy));
    let (c, s) = circle_lanes(turns);
    let centre = ox.eq(F32s::splat(0.0)) & oy.eq(F32s::splat(0.0));
    let zero = F32s::splat(0.0);
    (centre.select(zero, c * r), centre.select(zero, s * r))
}

/// Uniform over the cone of directions around +z with cos(half-angle) `cos_max`; density
/// 1 / (2 pi (1 - cos_max)).
#[inline]
pub fn uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let z = 1.0 - u.x * (1.0 - cos_max);
    let r = (1.0 - z * z).max(0.0).sqrt();
    let c = circle(u.y);
    Vec3::new(r * c.x, r * c.y, z)
}

/// Density of [`uniform_hemisphere`].
pub const UNIFORM_HEMISPHERE_PDF: f32 = 0.5 * FRAC_1_PI;

/// Cosine-weighted on the hemisphere around +z; density cos(theta) / pi.
#[inline]
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let r = u.x.sqrt();
    let c = circle(u.y);
    Vec3::new(r * c.x, r * c.y, (1.0 - u.x).max(0.0).sqrt())
}

/// Around +z with density (s + 1) / (2 pi) cos^s (the Phong lobe).
#[inline]
pub fn phong_lobe(u: Vec2, s: f32) -> Vec3 {
    let z = u.x.powf(1.0 / (s + 1.0));
    let r = (1.0 - z * z).max(0.0).sqrt();
    let c = circle(u.y);
    Vec3::new(r * c.x, r * c.y, z)
}

/// A GGX microfacet normal around +z with density D(h) cos(theta_h) (Walter et al. 2007).
#[inline]
pub fn ggx_normal(u: Vec2, alpha: f32) -> Vec3 {
    let tan2 = alpha * alpha * u.x / (1.0 - u.x).max(1e-12);
    let cos = 1.0 / (1.0 + tan2).sqrt();
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let c = circle(u.y);
    Vec3::new(sin * c.x, sin * c.y, cos)
}

/// The GGX normal distribution D(h) for cos(theta_h) = `cos`.
#[inline]
pub fn ggx_d(cos: f32, alpha: f32) -> f32 {
    if cos <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    // cos^2 (a2 - 1) + 1 written as sin^2 + cos^2 a2: for tiny alpha, a2 - 1 rounds to -1
    // and the usual form gives 0 (an infinite D) at cos = 1.
    let c2 = cos * cos;
    let d = (1.0 - c2).max(0.0) + c2 * a2;
    a2 / (PI * d * d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    /// Monte Carlo check that each warp's samples integrate f against its density correctly:
    /// E[g(w) / pdf(w)] over samples equals the integral of g over the hemisphere.
    #[test]
    fn densities_integrate_to_one_and_match_moments() {
        let mut rng = Pcg32::new(4, 2);
        let n = 200_000;
        let (mut cos_mean, mut one_uniform, mut lobe_mean) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..n {
            let u = Vec2::new(rng.next_f32(), rng.next_f32());
            let w = cosine_hemisphere(u);
            assert!(w.z >= 0.0 && (w.length() - 1.0).abs() < 1e-4);
            cos_mean += w.z as f64;
            one_uniform += 1.0 / UNIFORM_HEMISPHERE_PDF as f64 * uniform_hemisphere(u).z as f64;
            lobe_mean += phong_lobe(u, 10.0).z as f64;
        }
        // Cosine-weighted: E[cos] = 2/3; uniform: integral of cos = pi; Phong s=10: E[cos] =
        // (s+1)/(s+2).
        assert!((cos_mean / n as f64 - 2.0 / 3.0).abs() < 3e-3);
        assert!((one_uniform / n as f64 - PI as f64).abs() < 2e-2);
        assert!((lobe_mean / n as f64 - 11.0 / 12.0).abs() < 3e-3);
    }

    #[test]
    fn concentric_disk_lanes_is_the_scalar_warp_bit_for_bit() {
        // Random points, the centre, both diagonals (|x| = |y|), the axes and the edges.
        let mut rng = crate::sampling::Pcg32::new(7, 1);
        let mut points: Vec<Vec2> = (0..4000)
            .map(|_| Vec2::new(rng.next_f32(), rng.next_f32()))
            .collect();
        for a in [0.0, 0.25, 0.5, 0.75, 1.0 - f32::EPSILON / 2.0] {
            points.extend([Vec2::new(a, a), Vec2::new(a, 1.0 - a), Vec2::new(a, 0.5)]);
            points.push(Vec2::new(0.5, a));
        }
        for chunk in points.chunks(F32S_LANES) {
            let lane = |f: fn(&Vec2) -> f32| F32s::from_fn(|k| chunk.get(k).map_or(0.5, f));
            let (x, y) = concentric_disk_lanes([lane(|p| p.x), lane(|p| p.y)]);
            for (k, p) in chunk.iter().enumerate() {
                let want = concentric_disk(*p);
                assert_eq!(
                    (x.0[k].to_bits(), y.0[k].to_bits()),
                    (want.x.to_bits(), want.y.to_bits()),
                    "{p}"
                );
            }
        }
    }

    #[test]
    fn circle_matches_sin_and_cos() {
        for i in -12_500..=100_000 {
            let u = i as f32 / 100_000.0;
            let c = circle(u);
            let a = std::f64::consts::TAU * u as f64;
            assert!((c.x as f64 - a.cos()).abs() < 2e-7, "cos at {u}: {}", c.x);
            assert!((c.y as f64 - a.sin()).abs() < 2e-7, "sin at {u}: {}", c.y);
        }
        assert_eq!(circle(0.0), Vec2::new(1.0, 0.0));
        assert_eq!(circle(0.25), Vec2::new(0.0, 1.0));
        assert_eq!(circle(0.5), Vec2::new(-1.0, 0.0));
    }

    #[test]
    fn ggx_d_projected_integrates_to_one() {
        // integral D(h) cos(theta_h) dh = 1, estimated with uniform hemisphere samples.
        let mut rng = Pcg32::new(9, 9);
        for alpha in [0.1f32, 0.5, 1.0] {
            let n = 400_000;
            let mut sum = 0.0f64;
            for _ in 0..n {
                let h = uniform_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                sum += (ggx_d(h.z, alpha) * h.z / UNIFORM_HEMISPHERE_PDF) as f64;
            }
            let est = sum / n as f64;
            let tol = if alpha < 0.2 { 0.08 } else { 0.01 };
            assert!((est - 1.0).abs() < tol, "alpha {alpha}: {est}");
        }
    }
}
