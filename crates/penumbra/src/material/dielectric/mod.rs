//! Dielectric interfaces (glass, water): the exact unpolarised Fresnel reflectance, Snell's law,
//! and the scattering function of smooth and rough dielectrics as pbrt-v4's `DielectricBxDF`:
//!
//! - smooth (`brdf phong`, or roughness below 0.001, or `ior 1`): two delta lobes, mirror
//!   reflection with weight F and refraction with weight (1 - F) T / eta^2, chosen with
//!   probabilities F and 1 - F;
//! - rough (`brdf ggx`, alpha = roughness): GGX microfacets with height-correlated Smith
//!   shadowing, reflection `D G F / (4 |cos_i cos_o|)` and refraction (Walter et al. 2007)
//!   `T D G (1 - F) |wi.m wo.m| / (|cos_i cos_o| (wi.m + wo.m / eta')^2) / eta'^2`, sampled with
//!   visible normals (Heitz 2018) and the lobe chosen by F.
//!
//! Transport is of radiance: refracted radiance is divided by eta'^2, eta' the index of the
//! side light goes to over the side it comes from (radiance inside glass is eta^2 higher).
//! `T` is the material's `transmission` (a tint of refracted light); the material's diffuse and
//! specular colours play no part. Directions are unit vectors pointing away from the surface;
//! `n` is the outward normal (spheres' outside, triangles' counter-clockwise side), and the
//! index `ior` is the inside's over the outside's: a direction below `n` is inside.

use super::{BrdfKind, Material};
use crate::math::{orthonormal_basis, Vec2, Vec3};
use crate::sampling::warp::{circle, ggx_d};

/// Below this roughness a GGX dielectric is treated as smooth (pbrt-v4's threshold: the
/// distribution is too peaked for f32 evaluation).
pub(crate) const SMOOTH_ALPHA: f32 = 1e-3;

/// Unpolarised Fresnel reflectance of a dielectric interface with relative index `eta`
/// (inside over outside) for light arriving at cosine `cos_i` to the outward normal
/// (negative: from inside). 1 beyond the critical angle (total internal reflection).
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let mut cos_i = cos_i.clamp(-1.0, 1.0);
    let mut eta = eta;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    (r_parallel * r_parallel + r_perpendicular * r_perpendicular) / 2.0
}

/// Snell's law: `w` (unit, pointing away from the surface, on either side) refracted through
/// the interface with outward unit normal `n` and relative index `eta` (inside over outside).
/// Returns the refracted unit direction, on the other side, and the relative index of the
/// crossing (`eta` when `w` is outside, `1 / eta` when inside); `None` under total internal
/// reflection. With `eta` 1 the direction is `-w` exactly.
#[inline]
pub fn refract(w: Vec3, n: Vec3, eta: f32) -> Option<(Vec3, f32)> {
    if eta == 1.0 {
        return Some((-w, 1.0));
    }
    let (mut cos_i, mut eta, mut n) = (n.dot(w), eta, n);
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-w / eta + n * (cos_i / eta - cos_t), eta))
}

/// A direction sampled from a scattering function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    /// Unit direction toward the light (the continuation of the path).
    pub wi: Vec3,
    /// `f |cos_i| / pdf`: what the path throughput is multiplied by.
    pub weight: Vec3,
    /// Density per solid angle; for delta lobes the probability of the lobe chosen.
    pub pdf: f32,
    /// A delta lobe (smooth interface): no light sampling can find this direction.
    pub delta: bool,
    /// The direction crosses the interface (refraction) rather than reflecting.
    pub transmitted: bool,
    /// The relative index eta' of a refraction (the side light goes to over the side it
    /// comes from, seen from the viewer: the weight holds 1 / eta'^2); 1 for reflections.
    pub eta: f32,
}

/// Smith's Lambda for GGX at local direction `w`.
#[inline]
fn lambda(w: Vec3, alpha: f32) -> f32 {
    let c2 = w.z * w.z;
    if c2 == 0.0 {
        return f32::INFINITY;
    }
    let tan2 = (1.0 - c2).max(0.0) / c2;
    ((1.0 + alpha * alpha * tan2).sqrt() - 1.0) / 2.0
}

/// Smith masking for GGX, `1 / (1 + Lambda(w))`.
#[inline]
pub(crate) fn g1(w: Vec3, alpha: f32) -> f32 {
    1.0 / (1.0 + lambda(w, alpha))
}

/// Height-correlated masking-shadowing.
#[inline]
pub(crate) fn g(wo: Vec3, wi: Vec3, alpha: f32) -> f32 {
    1.0 / (1.0 + lambda(wo, alpha) + lambda(wi, alpha))
}

/// Density of visible normal `m` seen from `w`: G1(w) / |cos w| D(m) |w.m|.
#[inline]
fn d_visible(w: Vec3, m: Vec3, alpha: f32) -> f32 {
    g1(w, alpha) / w.z.abs() * ggx_d(m.z, alpha) * w.dot(m).abs()
}

/// A GGX normal distributed as [`d_visible`] from `w` (either hemisphere), after pbrt-v4.
#[inline]
pub(crate) fn sample_visible_normal(w: Vec3, alpha: f32, u: Vec2) -> Vec3 {
    let mut wh = Vec3::new(alpha * w.x, alpha * w.y, w.z).normalize();
    if wh.z < 0.0 {
        wh = -wh;
    }
    let t1 = if wh.z < 0.99999 {
        Vec3::new(-wh.y, wh.x, 0.0).normalize()
    } else {
        Vec3::X
    };
    let t2 = wh.cross(t1);
    let r = u.x.sqrt();
    let c = circle(u.y);
    let (px, mut py) = (r * c.x, r * c.y);
    let h = (1.0 - px * px).max(0.0).sqrt();
    let s = (1.0 + wh.z) / 2.0;
    py = (1.0 - s) * h + s * py;
    let pz = (1.0 - px * px - py * py).max(0.0).sqrt();
    let nh = t1 * px + t2 * py + wh * pz;
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(1e-6)).normalize()
}

/// The frame around `n`: world to local and back.
#[derive(Clone, Copy)]
pub(crate) struct Frame {
    t: Vec3,
    b: Vec3,
    n: Vec3,
}

impl Frame {
    #[inline]
    pub(crate) fn new(n: Vec3) -> Self {
        let (t, b) = orthonormal_basis(n);
        Frame { t, b, n }
    }
    #[inline]
    pub(crate) fn local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.t), v.dot(self.b), v.dot(self.n))
    }
    #[inline]
    pub(crate) fn world(&self, v: Vec3) -> Vec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }
}

/// The half vector of a reflection or refraction pair (local, upper hemisphere) and the
/// relative index eta' of the crossing (1 for reflections); `None` for degenerate pairs and
/// back-facing microfacets.
#[inline]
fn generalized_half(wo: Vec3, wi: Vec3, eta: f32) -> Option<(Vec3, f32, bool)> {
    let (co, ci) = (wo.z, wi.z);
    if co == 0.0 || ci == 0.0 {
        return None;
    }
    let reflect = co * ci > 0.0;
    let etap = if reflect {
        1.0
    } else if co > 0.0 {
        eta
    } else {
        1.0 / eta
    };
    let m = wi * etap + wo;
    if m.length_squared() == 0.0 {
        return None;
    }
    let mut m = m.normalize();
    if m.z < 0.0 {
        m = -m;
    }
    if m.dot(wi) * ci < 0.0 || m.dot(wo) * co < 0.0 {
        return None;
    }
    Some((m, etap, reflect))
}

impl Material {
    /// Whether the Monte Carlo integrators treat this material as a dielectric (nonzero
    /// `transmission`).
    #[inline]
    pub fn is_dielectric(&self) -> bool {
        // `brdf pbr`'s transmission is its own thin-walled lobe.
        self.transmission.max_element() > 0.0 && self.brdf != super::BrdfKind::Pbr
    }

    /// The GGX alpha of a rough dielectric; `None` for a smooth one (`brdf phong`, roughness
    /// below 0.001, or `ior 1`, which bends nothing).
    #[inline]
    pub fn dielectric_alpha(&self) -> Option<f32> {
        match self.brdf {
            BrdfKind::Ggx if self.roughness >= SMOOTH_ALPHA && self.ior != 1.0 => {
                Some(self.ggx_alpha())
            }
            _ => None,
        }
    }

    /// A dielectric whose lobes are deltas (light sampling is useless at it).
    #[inline]
    pub fn is_delta_dielectric(&self) -> bool {
        self.is_dielectric() && self.dielectric_alpha().is_none()
    }

    /// The dielectric's scattering function for outward unit normal `n` and unit `wo`, `wi`
    /// on either side (zero for smooth dielectrics: their lobes are deltas).
    pub fn dielectric_eval(&self, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
        let Some(alpha) = self.dielectric_alpha() else {
            return Vec3::ZERO;
        };
        let frame = Frame::new(n);
        let (wo, wi) = (frame.local(wo), frame.local(wi));
        let Some((m, etap, reflect)) = generalized_half(wo, wi, self.ior) else {
            return Vec3::ZERO;
        };
        let f = fresnel_dielectric(wo.dot(m), self.ior);
        let dg = ggx_d(m.z, alpha) * g(wo, wi, alpha);
        if reflect {
            Vec3::splat(dg * f / (4.0 * wi.z * wo.z).abs())
        } else {
            let s = wi.dot(m) + wo.dot(m) / etap;
            let denom = s * s * wi.z * wo.z;
            let ft = dg * (1.0 - f) * (wi.dot(m) * wo.dot(m) / denom).abs() / (etap * etap);
            self.transmission * ft
        }
    }

    /// Density per solid angle of [`Material::dielectric_sample`] (zero for smooth ones).
    pub fn dielectric_pdf(&self, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
        let Some(alpha) = self.dielectric_alpha() else {
            return 0.0;
        };
        let frame = Frame::new(n);
        let (wo, wi) = (frame.local(wo), frame.local(wi));
        let Some((m, etap, reflect)) = generalized_half(wo, wi, self.ior) else {
            return 0.0;
        };
        let r = fresnel_dielectric(wo.dot(m), self.ior);
        let visible = d_visible(wo, m, alpha);
        if reflect {
            visible / (4.0 * wo.dot(m).abs()) * r
        } else {
            let s = wi.dot(m) + wo.dot(m) / etap;
            visible * wi.dot(m).abs() / (s * s) * (1.0 - r)
        }
    }

    /// Samples the direction light arrives from: `uc` chooses reflection or refraction (by
    /// the Fresnel term), `u` the microfacet normal of a rough dielectric. `None` when the
    /// sample is lost (a reflection into the surface, a refraction past the critical angle
    /// of its microfacet).
    pub fn dielectric_sample(&self, n: Vec3, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let eta = self.ior;
        let Some(alpha) = self.dielectric_alpha() else {
            let r = fresnel_dielectric(n.dot(wo), eta);
            if uc < r {
                return Some(BsdfSample {
                    wi: n * (2.0 * n.dot(wo)) - wo,
                    weight: Vec3::ONE,
                    pdf: r,
                    delta: true,
                    transmitted: false,
                    eta: 1.0,
                });
            }
            let (wi, etap) = refract(wo, n, eta)?;
            return Some(BsdfSample {
                wi,
                weight: self.transmission / (etap * etap),
                pdf: 1.0 - r,
                delta: true,
                transmitted: true,
                eta: etap,
            });
        };
        let frame = Frame::new(n);
        let wo = frame.local(wo);
        if wo.z == 0.0 {
            return None;
        }
        let m = sample_visible_normal(wo, alpha, u);
        let r = fresnel_dielectric(wo.dot(m), eta);
        let visible = d_visible(wo, m, alpha);
        if uc < r {
            let wi = m * (2.0 * wo.dot(m)) - wo;
            if wi.z * wo.z <= 0.0 {
                return None;
            }
            // f |cos_i| / pdf = G / G1(wo).
            return Some(BsdfSample {
                wi: frame.world(wi),
                weight: Vec3::splat(g(wo, wi, alpha) / g1(wo, alpha)),
                pdf: visible / (4.0 * wo.dot(m).abs()) * r,
                delta: false,
                transmitted: false,
                eta: 1.0,
            });
        }
        let (wi, etap) = refract(wo, m, eta)?;
        if wi.z * wo.z >= 0.0 {
            return None;
        }
        let s = wi.dot(m) + wo.dot(m) / etap;
        let pdf = visible * wi.dot(m).abs() / (s * s) * (1.0 - r);
        if !(pdf > 0.0) {
            return None;
        }
        Some(BsdfSample {
            wi: frame.world(wi),
            weight: self.transmission * (g(wo, wi, alpha) / g1(wo, alpha) / (etap * etap)),
            pdf,
            delta: false,
            transmitted: true,
            eta: etap,
        })
    }
}

#[cfg(test)]
mod tests;
