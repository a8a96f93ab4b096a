//! The CSE168 reflectance models, evaluated, sampled and with their densities:
//!
//! - Phong: `f = kd/pi + ks (s+2)/(2 pi) max(r.wi, 0)^s`, r the mirror direction of wo;
//! - GGX: `f = kd/pi + F G D / (4 (n.wi)(n.wo))`, alpha = roughness, Schlick F with F0 = ks,
//!   Smith G for GGX.
//!
//! Importance sampling picks the specular lobe with probability
//! `t = mean(ks) / (mean(kd) + mean(ks))` (for GGX at least 1/4, as the course does), else a
//! cosine-weighted diffuse direction; the density is the mixture of both.

use super::{BrdfKind, Material};
use crate::math::{Vec2, Vec3};
use crate::sampling::warp::{cosine_hemisphere, ggx_d, ggx_normal, phong_lobe, to_world};
use std::f32::consts::{FRAC_1_PI, PI};

#[inline]
fn mean(v: Vec3) -> f32 {
    (v.x + v.y + v.z) / 3.0
}

#[inline]
fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    n * (2.0 * n.dot(wo)) - wo
}

/// Smith G1 for GGX.
#[inline]
fn g1(n: Vec3, v: Vec3, alpha: f32) -> f32 {
    let c = n.dot(v);
    if c <= 0.0 {
        return 0.0;
    }
    let tan2 = (1.0 - c * c).max(0.0) / (c * c);
    2.0 / (1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}

/// GGX alphas are kept in this range: below it the lobe is a numerical spike, above it
/// alpha squared overflows (D would be inf / inf). Nothing visible changes at either end.
pub(crate) const GGX_ALPHA_RANGE: (f32, f32) = (1e-4, 1e4);

impl Material {
    /// The GGX alpha: `roughness` clamped to 1e-4..1e4 (`GGX_ALPHA_RANGE`).
    #[inline]
    pub fn ggx_alpha(&self) -> f32 {
        self.roughness.clamp(GGX_ALPHA_RANGE.0, GGX_ALPHA_RANGE.1)
    }

    /// Whether the material scatters by its Lambertian lobe alone: not a dielectric, no
    /// specular colour, and never sampling a specular lobe (GGX samples its lobe a quarter
    /// of the time even without a specular colour). Only these materials reach the path
    /// tracer's lanes (`integrator/path/lanes.rs`, `queue_lane`); others take the scalar vertex.
    /// Diffuse textures and maps that bend the shading normal keep a material Lambertian;
    /// maps that give it specular colour or emission do not.
    #[inline]
    pub fn is_lambertian(&self) -> bool {
        let maps = &self.maps;
        self.brdf != BrdfKind::Pbr
            && !self.is_dielectric()
            && self.specular == Vec3::ZERO
            && self.specular_probability() == 0.0
            && maps.specular.is_none()
            && maps.emission.is_none()
    }

    /// Probability of sampling the specular lobe.
    #[inline]
    pub fn specular_probability(&self) -> f32 {
        if self.specular == Vec3::ZERO && self.brdf == BrdfKind::Phong {
            // Most surfaces (the value below is 0 too, without its division).
            return 0.0;
        }
        let (d, s) = (mean(self.diffuse), mean(self.specular));
        if d + s <= 0.0 {
            return 0.0;
        }
        let t = s / (d + s);
        match self.brdf {
            BrdfKind::Phong => t,
            BrdfKind::Ggx => t.max(0.25),
            // Its own sampling chooses lobes ([`PbrSurface::sample`]).
            BrdfKind::Pbr => 1.0,
        }
    }

    /// The BRDF for unit `n`, `wo` (toward the viewer) and `wi` (toward the light), both on
    /// the side of `n`; zero below the surface. Inlined for the common diffuse-only case,
    /// the specular lobes out of line. Lane twin of the diffuse-only case: `lambert` in
    /// `integrator/path/lanes/vertex.rs`.
    #[inline]
    pub fn eval(&self, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
        if self.brdf == BrdfKind::Pbr {
            return self.pbr_surface().eval(n, wo, wi);
        }
        let (cos_i, cos_o) = (n.dot(wi), n.dot(wo));
        if cos_i <= 0.0 || cos_o <= 0.0 {
            return Vec3::ZERO;
        }
        let diffuse = self.diffuse * FRAC_1_PI;
        if self.specular == Vec3::ZERO {
            // Most surfaces: no lobe to evaluate (and no powf).
            return diffuse;
        }
        diffuse + self.eval_specular(n, wo, wi, cos_i, cos_o)
    }

    /// The specular lobe of [`Material::eval`].
    fn eval_specular(&self, n: Vec3, wo: Vec3, wi: Vec3, cos_i: f32, cos_o: f32) -> Vec3 {
        match self.brdf {
            BrdfKind::Phong => {
                let rw = reflect(wo, n).dot(wi).max(0.0);
                let s = self.shininess;
                self.specular * ((s + 2.0) / (2.0 * PI) * rw.powf(s))
            }
            BrdfKind::Pbr => self.pbr_surface().eval(n, wo, wi),
            BrdfKind::Ggx => {
                let h = (wi + wo).normalize();
                let a = self.ggx_alpha();
                let d = ggx_d(n.dot(h), a);
                let g = g1(n, wi, a) * g1(n, wo, a);
                let f = self.specular
                    + (Vec3::ONE - self.specular) * (1.0 - wi.dot(h)).max(0.0).powi(5);
                f * (g * d / (4.0 * cos_i * cos_o))
            }
        }
    }

    /// Samples `wi` from the mixture; `u` picks the lobe, `v` the direction.
    #[inline]
    pub fn sample(&self, n: Vec3, wo: Vec3, u: f32, v: Vec2) -> Vec3 {
        if self.brdf == BrdfKind::Pbr {
            // Integrators take its delta lobes from `PbrSurface::sample` itself.
            return self.pbr_surface().sample(n, wo, u, v).map_or(n, |s| s.wi);
        }
        let t = self.specular_probability();
        if u >= t {
            return to_world(n, cosine_hemisphere(v));
        }
        self.sample_specular(n, wo, v)
    }

    /// A direction from the specular lobe of [`Material::sample`].
    fn sample_specular(&self, n: Vec3, wo: Vec3, v: Vec2) -> Vec3 {
        match self.brdf {
            BrdfKind::Phong => to_world(reflect(wo, n), phong_lobe(v, self.shininess)),
            BrdfKind::Ggx | BrdfKind::Pbr => {
                let h = to_world(n, ggx_normal(v, self.ggx_alpha()));
                reflect(wo, h)
            }
        }
    }

    /// Density of [`Material::sample`] (solid angle).
    #[inline]
    pub fn pdf(&self, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
        if self.brdf == BrdfKind::Pbr {
            return self.pbr_surface().pdf(n, wo, wi);
        }
        let cos_i = n.dot(wi);
        if cos_i <= 0.0 {
            return 0.0;
        }
        let t = self.specular_probability();
        let diffuse = cos_i * FRAC_1_PI;
        if t == 0.0 {
            return diffuse;
        }
        (1.0 - t) * diffuse + t * self.pdf_specular(n, wo, wi)
    }

    /// Density of the specular lobe of [`Material::sample`].
    fn pdf_specular(&self, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
        match self.brdf {
            BrdfKind::Phong => {
                let s = self.shininess;
                (s + 1.0) / (2.0 * PI) * reflect(wo, n).dot(wi).max(0.0).powf(s)
            }
            BrdfKind::Ggx | BrdfKind::Pbr => {
                let h = (wi + wo).normalize();
                let hw = h.dot(wi);
                if hw <= 0.0 {
                    0.0
                } else {
                    ggx_d(n.dot(h), self.ggx_alpha()) * n.dot(h) / (4.0 * hw)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::warp::{uniform_hemisphere, UNIFORM_HEMISPHERE_PDF};
    use crate::sampling::Pcg32;

    fn materials() -> Vec<Material> {
        let base = Material {
            ambient: Vec3::ZERO,
            ..Material::default()
        };
        vec![
            Material {
                diffuse: Vec3::splat(0.5),
                ..base
            },
            Material {
                diffuse: Vec3::splat(0.3),
                specular: Vec3::splat(0.4),
                shininess: 20.0,
                ..base
            },
            Material {
                diffuse: Vec3::splat(0.2),
                specular: Vec3::splat(0.5),
                brdf: BrdfKind::Ggx,
                roughness: 0.3,
                ..base
            },
            Material {
                specular: Vec3::splat(0.9),
                brdf: BrdfKind::Ggx,
                roughness: 1.0,
                ..base
            },
        ]
    }

    #[test]
    fn pdf_integrates_to_one_and_sampling_matches_it() {
        // Uniform-sample estimate of the integral of the pdf (1), and the importance-sampled
        // estimate of the reflected cosine-weighted BRDF against the uniform one.
        let n = Vec3::Z;
        let wo = Vec3::new(0.3, 0.1, 0.9).normalize();
        let mut rng = Pcg32::new(3, 3);
        for (k, m) in materials().iter().enumerate() {
            let count = 300_000;
            let (mut pdf_int, mut uni, mut imp) = (0.0f64, 0.0f64, 0.0f64);
            for _ in 0..count {
                let w = uniform_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                pdf_int += (m.pdf(n, wo, w) / UNIFORM_HEMISPHERE_PDF) as f64;
                uni += (m.eval(n, wo, w).x * w.z / UNIFORM_HEMISPHERE_PDF) as f64;
                let s = m.sample(
                    n,
                    wo,
                    rng.next_f32(),
                    Vec2::new(rng.next_f32(), rng.next_f32()),
                );
                let p = m.pdf(n, wo, s);
                if p > 0.0 {
                    imp += (m.eval(n, wo, s).x * s.z.max(0.0) / p) as f64;
                }
            }
            let (pdf_int, uni, imp) = (
                pdf_int / count as f64,
                uni / count as f64,
                imp / count as f64,
            );
            // Lobes sampled around the mirror or a microfacet normal lose the part that falls
            // below the horizon (those samples carry zero), so the hemisphere integral is at
            // most one.
            assert!(
                pdf_int < 1.02 && pdf_int > 0.4,
                "material {k}: pdf integrates to {pdf_int}"
            );
            assert!(
                (uni - imp).abs() < 0.03 * uni.max(0.05),
                "material {k}: {uni} vs {imp}"
            );
        }
    }

    #[test]
    fn diffuse_albedo_and_energy_bounds() {
        // A white Lambertian reflects everything. Single-scattering GGX at roughness 1 with
        // F = 1 keeps only about 0.31 near normal incidence: with D = 1/pi and
        // G1 = 2 cos / (1 + cos) the albedo is G1(wo) (1 - ln 2) / cos_o.
        let n = Vec3::Z;
        let wo = Vec3::new(0.0, 0.2, 1.0).normalize();
        let mut rng = Pcg32::new(5, 6);
        let white = Material {
            diffuse: Vec3::ONE,
            ambient: Vec3::ZERO,
            ..Material::default()
        };
        let ggx = Material {
            specular: Vec3::ONE,
            ambient: Vec3::ZERO,
            brdf: BrdfKind::Ggx,
            roughness: 1.0,
            ..Material::default()
        };
        let closed = (1.0 - 2f64.ln()) / wo.z as f64 * g1(n, wo, 1.0) as f64;
        for (m, lo, hi) in [(white, 0.98, 1.02), (ggx, closed - 0.01, closed + 0.01)] {
            let count = 300_000;
            let mut sum = 0.0f64;
            for _ in 0..count {
                let w = uniform_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                sum += (m.eval(n, wo, w).x * w.z / UNIFORM_HEMISPHERE_PDF) as f64;
            }
            let albedo = sum / count as f64;
            assert!(albedo > lo && albedo < hi, "{albedo}");
        }
    }

    #[test]
    fn extreme_roughness_gives_finite_values() {
        let n = Vec3::Z;
        let mut rng = Pcg32::new(9, 9);
        for roughness in [0.0, 1e-30, 1e-4, 0.5, 50.0, 1e10, 1e20, f32::MAX] {
            let m = Material {
                specular: Vec3::splat(0.8),
                diffuse: Vec3::splat(0.1),
                brdf: BrdfKind::Ggx,
                roughness,
                ..Material::default()
            };
            for _ in 0..2000 {
                let wo = uniform_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
                let wi = m.sample(
                    n,
                    wo,
                    rng.next_f32(),
                    Vec2::new(rng.next_f32(), rng.next_f32()),
                );
                assert!(wi.is_finite(), "roughness {roughness}: sampled {wi}");
                let (f, p) = (m.eval(n, wo, wi), m.pdf(n, wo, wi));
                assert!(
                    f.is_finite() && p.is_finite(),
                    "roughness {roughness}: f {f} pdf {p}"
                );
            }
        }
    }
}
