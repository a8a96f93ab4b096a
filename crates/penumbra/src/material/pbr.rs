//! The glTF 2.0 metallic-roughness material (glTF 2.0 specification, Appendix B) with thin-walled
//! transmission (`KHR_materials_transmission` without `KHR_materials_volume`), evaluated,
//! sampled and with its density.
//!
//! With V toward the viewer, L toward the light, H = normalize(L + V), alpha = roughness^2,
//! Schlick's `F(f0) = f0 + (1 - f0) (1 - |V.H|)^5` and the dielectric
//! `f0_dielectric = ((ior - 1) / (ior + 1))^2` (0.04 for the default 1.5):
//!
//! - `specular_brdf = D Vis`: GGX `D` and the spec's height-correlated Smith visibility
//!   `Vis = G2 / (4 |N.L| |N.V|)`, `G2 = 1 / (1 + Lambda(V) + Lambda(L))`;
//! - `dielectric = mix(mix(baseColor / pi, specular_btdf baseColor, transmission),
//!   specular_brdf, F(f0_dielectric))` (`fresnel_mix`);
//! - `metal = F(baseColor) specular_brdf` (`conductor_fresnel`);
//! - `material = mix(dielectric, metal, metallic)`.
//!
//! Both Fresnel mixtures are linear in f0, so the specular part is `F(F0) D Vis` with
//! `F0 = mix(f0_dielectric, baseColor, metallic)`; the diffuse part is
//! `(1 - metallic) (1 - transmission) (1 - F(f0_dielectric)) baseColor / pi`, as the spec's
//! mix writes it (not `(1 - F(F0)) c_diff / pi`, which differs for metallic strictly between 0
//! and 1). As the spec warns ("Coupling Diffuse and Specular Reflection"), this coupling does
//! not conserve energy: the diffuse lobe loses F at V.H, small for most L when V is grazing,
//! while the specular lobe reflects about F(N.V), so a white dielectric's albedo exceeds 1
//! there (1.6 for a smooth one at N.V = 0.08). Metals and full transmission stay within 1.
//!
//! The thin-walled BTDF is the specular lobe mirrored through the surface: for L below, L' is
//! L mirrored across the tangent plane, `H_T = normalize(V + L')`, and
//! `specular_btdf = D(H_T) G1(V) G1(L) / (4 |N.L| |N.V|)`, the extension's separable Smith
//! term; the Fresnel of `fresnel_mix` is taken at V.H_T. The extension writes its step
//! functions on `H_T.L / N.L`; on the mirrored L' both are always 1, and keeping them would
//! cut the grazing part of the mirrored lobe and make the BTDF non-reciprocal, so the lobe is
//! mirrored whole. A smooth sheet passes a ray straight on (`wi = -wo`).
//!
//! Sampling picks a lobe by an estimate of its energy at `wo` (the Fresnel terms at the normal
//! times the colours), then a direction: visible GGX normals (Heitz 2018) reflected, and
//! mirrored below for transmission, or cosine-weighted for the diffuse lobe. A reflection that
//! goes into the surface is lost (no sample), so the density integrates to the probability of
//! keeping a sample (about 0.5 for roughness 1 at normal incidence, near 1 for smooth lobes).
//! Weights are `f |cos| / pdf` of the whole mixture of non-delta lobes.
//!
//! Conventions as `brdf.rs`: unit `n`, `wo` (toward the viewer) and `wi` (toward the light);
//! `n` is the shading normal on the viewer's side. `wo` at or below the horizon of `n`
//! scatters nothing (eval and pdf 0, no sample); `wi` below it is transmission. The material
//! is the same seen from either side, so a caller shades the back of a sheet with `-n`.
//! Parameters outside their ranges are clamped: metallic, roughness and transmission to
//! [0, 1], base colour to at least 0.

use super::dielectric::{g, g1, sample_visible_normal, Frame, SMOOTH_ALPHA};
use crate::math::{Vec2, Vec3};
use crate::sampling::warp::{cosine_hemisphere, ggx_d};
use std::f32::consts::FRAC_1_PI;

/// The smallest weight the specular lobe's sampling probability is given: its estimate, the
/// Fresnel term at the normal, is zero for an f0 of zero at normal incidence, where the lobe
/// still reflects off tilted microfacets.
const MIN_SPECULAR_WEIGHT: f32 = 1e-3;

/// The parameters of the glTF metallic-roughness material at a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PbrSurface {
    /// `baseColorFactor` (linear RGB): the diffuse albedo of the dielectric, f0 of the metal,
    /// the tint of transmitted light.
    pub base_color: Vec3,
    /// `metallicFactor`, 0 (dielectric) to 1 (metal).
    pub metallic: f32,
    /// `roughnessFactor`, perceptual: the GGX alpha is its square. Below an alpha of 0.001
    /// (roughness about 0.032: the dielectric's limit, where f32 no longer resolves the
    /// distribution's peak) the specular and transmission lobes are deltas.
    pub roughness: f32,
    /// `transmissionFactor`: the share of the light not reflected specularly that passes
    /// through the (thin) surface rather than being diffusely reflected.
    pub transmission: f32,
    /// `ior` (`KHR_materials_ior`): sets the dielectric f0 = ((ior - 1) / (ior + 1))^2; the
    /// thin surface bends nothing, so it plays no other part.
    pub ior: f32,
}

impl Default for PbrSurface {
    /// glTF's defaults: base colour 1, metallic 1, roughness 1, no transmission, ior 1.5.
    fn default() -> Self {
        PbrSurface {
            base_color: Vec3::ONE,
            metallic: 1.0,
            roughness: 1.0,
            transmission: 0.0,
            ior: 1.5,
        }
    }
}

/// A direction sampled from a [`PbrSurface`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PbrSample {
    /// Unit direction toward the light; below `n` for transmission.
    pub wi: Vec3,
    /// What the path throughput is multiplied by: `f |cos_i| / pdf` for the non-delta lobes,
    /// the lobe's weight over its choice probability for a delta lobe.
    pub weight: Vec3,
    /// Density per solid angle of the non-delta lobes together ([`PbrSurface::pdf`] of `wi`);
    /// for a delta lobe, the probability of choosing it.
    pub pdf: f32,
    /// `wi` comes from a delta lobe (smooth reflection or transmission): no light sampling
    /// finds it, and eval and pdf leave it out.
    pub delta: bool,
}

/// What [`PbrSurface`]'s lobes need, derived once per query from the clamped parameters.
#[derive(Clone, Copy)]
struct Lobes {
    /// GGX alpha.
    alpha: f32,
    /// The specular and transmission lobes are deltas.
    smooth: bool,
    /// f0 of the dielectric's Fresnel term.
    f0_dielectric: f32,
    /// f0 of the whole specular lobe, `mix(f0_dielectric, base, metallic)`.
    f0: Vec3,
    /// Diffuse reflectance before the dielectric Fresnel term:
    /// `(1 - metallic) (1 - transmission) base`.
    diffuse: Vec3,
    /// Transmittance before the dielectric Fresnel term: `(1 - metallic) transmission base`.
    transmit: Vec3,
}

/// The probabilities of sampling each lobe at one `wo`.
#[derive(Clone, Copy)]
struct LobeChoice {
    specular: f32,
    transmit: f32,
    diffuse: f32,
}

/// Schlick's `(1 - cos)^5`.
#[inline]
fn schlick_weight(cos: f32) -> f32 {
    let m = (1.0 - cos).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// `v` mirrored across the tangent plane (local frame).
#[inline]
fn mirror(v: Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, -v.z)
}

/// `wo` reflected about the unit normal `m`.
#[inline]
fn reflect(wo: Vec3, m: Vec3) -> Vec3 {
    m * (2.0 * wo.dot(m)) - wo
}

impl Lobes {
    #[inline]
    fn new(s: &PbrSurface) -> Self {
        let metallic = s.metallic.clamp(0.0, 1.0);
        let transmission = s.transmission.clamp(0.0, 1.0);
        let roughness = s.roughness.clamp(0.0, 1.0);
        let base = s.base_color.max(Vec3::ZERO);
        let alpha = roughness * roughness;
        let r = (s.ior - 1.0) / (s.ior + 1.0);
        let f0_dielectric = r * r;
        let dielectric = 1.0 - metallic;
        Lobes {
            alpha,
            smooth: !(alpha >= SMOOTH_ALPHA),
            f0_dielectric,
            // Written as a weighted sum (not `lerp`) so that metallic 1 gives base exactly.
            f0: Vec3::splat(f0_dielectric * dielectric) + base * metallic,
            diffuse: base * (dielectric * (1.0 - transmission)),
            transmit: base * (dielectric * transmission),
        }
    }

    /// The specular lobe's Fresnel term at `cos` = |V.H|.
    #[inline]
    fn fresnel(&self, cos: f32) -> Vec3 {
        self.f0 + (Vec3::ONE - self.f0) * schlick_weight(cos)
    }

    /// The dielectric's Fresnel term at `cos`: what the diffuse and transmission lobes lose.
    #[inline]
    fn fresnel_dielectric(&self, cos: f32) -> f32 {
        self.f0_dielectric + (1.0 - self.f0_dielectric) * schlick_weight(cos)
    }

    /// Each lobe's share of the scattered energy at `cos_o`, estimated with the Fresnel terms
    /// at the normal (their values for a smooth surface).
    #[inline]
    fn choice(&self, cos_o: f32) -> LobeChoice {
        let fd = 1.0 - self.fresnel_dielectric(cos_o);
        let specular = (self.fresnel(cos_o).element_sum() / 3.0).max(MIN_SPECULAR_WEIGHT);
        let transmit = self.transmit.element_sum() / 3.0 * fd;
        let diffuse = self.diffuse.element_sum() / 3.0 * fd;
        // Divided rather than scaled by the reciprocal, so that a lone lobe gets exactly 1.
        let total = specular + transmit + diffuse;
        LobeChoice {
            specular: specular / total,
            transmit: transmit / total,
            diffuse: diffuse / total,
        }
    }

    /// The BSDF in the local frame (`wo.z > 0`), delta lobes left out.
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wi.z > 0.0 {
            let h = (wo + wi).normalize();
            let cos_oh = wo.dot(h);
            let diffuse = self.diffuse * ((1.0 - self.fresnel_dielectric(cos_oh)) * FRAC_1_PI);
            if self.smooth {
                return diffuse;
            }
            let dv = ggx_d(h.z, self.alpha) * g(wo, wi, self.alpha) / (4.0 * wo.z * wi.z);
            diffuse + self.fresnel(cos_oh) * dv
        } else if wi.z < 0.0 && !self.smooth && self.transmit != Vec3::ZERO {
            let wm = mirror(wi);
            let h = (wo + wm).normalize();
            let dv = ggx_d(h.z, self.alpha) * g1(wo, self.alpha) * g1(wm, self.alpha)
                / (4.0 * wo.z * wm.z);
            self.transmit * ((1.0 - self.fresnel_dielectric(wo.dot(h))) * dv)
        } else {
            Vec3::ZERO
        }
    }

    /// Density of a reflection about a visible normal from `wo` toward `wi` (both upper):
    /// `D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 cos_o)`.
    #[inline]
    fn visible_reflection_pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let h = (wo + wi).normalize();
        g1(wo, self.alpha) * ggx_d(h.z, self.alpha) / (4.0 * wo.z)
    }

    /// The density of [`PbrSurface::sample`]'s non-delta lobes in the local frame.
    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3, p: LobeChoice) -> f32 {
        if wi.z > 0.0 {
            let diffuse = p.diffuse * wi.z * FRAC_1_PI;
            if self.smooth {
                return diffuse;
            }
            diffuse + p.specular * self.visible_reflection_pdf(wo, wi)
        } else if wi.z < 0.0 && !self.smooth && p.transmit > 0.0 {
            p.transmit * self.visible_reflection_pdf(wo, mirror(wi))
        } else {
            0.0
        }
    }
}

impl PbrSurface {
    /// The BSDF `f` (no cosine) for unit `n` (the shading normal on `wo`'s side), `wo` and
    /// `wi`; `wi` below `n` is thin-walled transmission. Delta lobes are left out (see
    /// [`PbrSample::delta`]); zero for `wo` at or below the horizon.
    #[inline]
    pub fn eval(&self, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
        let frame = Frame::new(n);
        let wo = frame.local(wo);
        if !(wo.z > 0.0) {
            return Vec3::ZERO;
        }
        Lobes::new(self).eval(wo, frame.local(wi))
    }

    /// Density per solid angle with which [`PbrSurface::sample`] returns `wi` from a non-delta
    /// lobe. Over the sphere it integrates to the probability that a sample comes from one and
    /// is not lost.
    #[inline]
    pub fn pdf(&self, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
        let frame = Frame::new(n);
        let wo = frame.local(wo);
        if !(wo.z > 0.0) {
            return 0.0;
        }
        let lobes = Lobes::new(self);
        lobes.pdf(wo, frame.local(wi), lobes.choice(wo.z))
    }

    /// Samples the direction light arrives from: `u` chooses the lobe (specular, transmission
    /// or diffuse, in proportion to estimates of their energy at `wo`: the Fresnel terms at
    /// the normal, times the colours), `v` the direction (visible GGX normals, Heitz 2018,
    /// mirrored below the surface for transmission; cosine-weighted for the diffuse lobe).
    /// `None` when `wo` is at or below the horizon or the sample is lost (a reflection off a
    /// microfacet into the surface).
    #[inline]
    pub fn sample(&self, n: Vec3, wo: Vec3, u: f32, v: Vec2) -> Option<PbrSample> {
        let frame = Frame::new(n);
        let wo_world = wo;
        let wo = frame.local(wo);
        if !(wo.z > 0.0) {
            return None;
        }
        let lobes = Lobes::new(self);
        let p = lobes.choice(wo.z);
        let wi = if u < p.specular {
            if lobes.smooth {
                // The mirror: H = n, so the Fresnel term is at cos_o.
                return Some(PbrSample {
                    wi: reflect(wo_world, n),
                    weight: lobes.fresnel(wo.z) / p.specular,
                    pdf: p.specular,
                    delta: true,
                });
            }
            let wi = reflect(wo, sample_visible_normal(wo, lobes.alpha, v));
            if wi.z <= 0.0 {
                // Into the surface: lost, as the density counts the lobe above it only.
                return None;
            }
            wi
        } else if u < p.specular + p.transmit {
            if lobes.smooth {
                return Some(PbrSample {
                    wi: -wo_world,
                    weight: lobes.transmit * ((1.0 - lobes.fresnel_dielectric(wo.z)) / p.transmit),
                    pdf: p.transmit,
                    delta: true,
                });
            }
            let wr = reflect(wo, sample_visible_normal(wo, lobes.alpha, v));
            if wr.z <= 0.0 {
                // Lost as above, before the mirroring.
                return None;
            }
            mirror(wr)
        } else {
            cosine_hemisphere(v)
        };
        let pdf = lobes.pdf(wo, wi, p);
        if !(pdf > 0.0) {
            // On the horizon.
            return None;
        }
        Some(PbrSample {
            wi: frame.world(wi),
            weight: lobes.eval(wo, wi) * (wi.z.abs() / pdf),
            pdf,
            delta: false,
        })
    }

    /// Whether some lobe is a delta (roughness below the smooth limit): only
    /// [`PbrSurface::sample`] finds its directions (flagged [`PbrSample::delta`]); eval, pdf and
    /// light sampling see the other lobes alone.
    #[inline]
    pub fn has_delta(&self) -> bool {
        Lobes::new(self).smooth
    }

    /// Whether every lobe is a delta: smooth, and no diffuse reflection (metallic 1,
    /// transmission 1 or a black base colour). Light sampling is useless here.
    #[inline]
    pub fn is_delta_only(&self) -> bool {
        let lobes = Lobes::new(self);
        lobes.smooth && lobes.diffuse == Vec3::ZERO
    }
}

#[cfg(test)]
mod tests;
