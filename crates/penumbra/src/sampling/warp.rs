//! Warps from the unit square to directions, with their densities (pbrt-v4, ch. A.5).

use crate::math::{orthonormal_basis, Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI, TAU};

/// `local` (z up) expressed in the frame around unit `n`.
#[inline]
pub fn to_world(n: Vec3, local: Vec3) -> Vec3 {
    let (t, b) = orthonormal_basis(n);
    t * local.x + b * local.y + n * local.z
}

/// Uniform on the hemisphere around +z; density 1 / (2 pi).
#[inline]
pub fn uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = TAU * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform on the unit disk, by Shirley and Chiu's concentric map (strata stay compact).
#[inline]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = u * 2.0 - Vec2::ONE;
    if o == Vec2::ZERO {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, std::f32::consts::FRAC_PI_4 * (o.y / o.x))
    } else {
        (
            o.y,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (o.x / o.y),
        )
    };
    Vec2::new(r * theta.cos(), r * theta.sin())
}

/// Uniform over the cone of directions around +z with cos(half-angle) `cos_max`; density
/// 1 / (2 pi (1 - cos_max)).
#[inline]
pub fn uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let z = 1.0 - u.x * (1.0 - cos_max);
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = TAU * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Density of [`uniform_hemisphere`].
pub const UNIFORM_HEMISPHERE_PDF: f32 = 0.5 * FRAC_1_PI;

/// Cosine-weighted on the hemisphere around +z; density cos(theta) / pi.
#[inline]
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let r = u.x.sqrt();
    let phi = TAU * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u.x).max(0.0).sqrt())
}

/// Around +z with density (s + 1) / (2 pi) cos^s (the Phong lobe).
#[inline]
pub fn phong_lobe(u: Vec2, s: f32) -> Vec3 {
    let z = u.x.powf(1.0 / (s + 1.0));
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = TAU * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// A GGX microfacet normal around +z with density D(h) cos(theta_h) (Walter et al. 2007).
#[inline]
pub fn ggx_normal(u: Vec2, alpha: f32) -> Vec3 {
    let tan2 = alpha * alpha * u.x / (1.0 - u.x).max(1e-12);
    let cos = 1.0 / (1.0 + tan2).sqrt();
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let phi = TAU * u.y;
    Vec3::new(sin * phi.cos(), sin * phi.sin(), cos)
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
