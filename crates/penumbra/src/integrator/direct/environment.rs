//! The direct integrator's light from the environment: light samples toward it and samples
//! of the surface's scattering that escape the scene, combined by the power heuristic
//! (Veach 1997), as many of each as `lightsamples` says.

use super::{DirectIntegrator, ShadowBatch, SHADOW_BATCH};
use crate::integrator::lighting::{environment_candidate, power_heuristic, ShadingPoint};
use crate::integrator::TraceContext;
use crate::light::EnvironmentLight;
use crate::material::Material;
use crate::math::{Vec2, Vec3};
use crate::scene::Scene;

/// How a surface scatters light for the environment's estimate: the three families of
/// materials, each with its own evaluation and sampling.
#[derive(Clone, Copy)]
enum Scattering<'a> {
    /// Lambertian, Phong and GGX reflection (`Material::eval`, `sample`, `pdf`).
    Reflective(&'a Material),
    /// The metallic-roughness material, reflection only (as its light samples).
    Pbr(crate::material::PbrSurface),
    /// A rough dielectric, both sides; `n` its outward shading normal.
    Dielectric(&'a Material, Vec3),
}

/// A direction drawn from a [`Scattering`]: `f |cos| / pdf`, the density, and whether it
/// came from a delta lobe (which light sampling cannot find: full weight).
struct Scattered {
    wi: Vec3,
    weight: Vec3,
    pdf: f32,
    delta: bool,
}

impl Scattering<'_> {
    /// `f |cos|` toward `wi` and the density with which [`Scattering::sample`] draws it
    /// (zero where shading and geometric normals disagree on the side: no leaks).
    fn eval(&self, sp: &ShadingPoint, wi: Vec3) -> (Vec3, f32) {
        match *self {
            Scattering::Reflective(m) => {
                let cos = sp.n.dot(wi).max(0.0);
                (m.eval(sp.n, sp.wo, wi) * cos, m.pdf(sp.n, sp.wo, wi))
            }
            Scattering::Pbr(s) => {
                let cos = sp.n.dot(wi).max(0.0);
                (s.eval(sp.n, sp.wo, wi) * cos, s.pdf(sp.n, sp.wo, wi))
            }
            Scattering::Dielectric(m, n) => {
                // Both outward (`sp.ng` faces the viewer, who may be inside).
                let ng = if sp.front { sp.ng } else { -sp.ng };
                if (n.dot(wi) > 0.0) != (ng.dot(wi) > 0.0) {
                    return (Vec3::ZERO, 0.0);
                }
                let f = m.dielectric_eval(n, sp.wo, wi) * n.dot(wi).abs();
                (f, m.dielectric_pdf(n, sp.wo, wi))
            }
        }
    }

    /// A direction drawn with `uc` (the lobe) and `u`; `None` where the draw is lost or
    /// leaves on the wrong side of the geometry.
    fn sample(&self, sp: &ShadingPoint, uc: f32, u: Vec2) -> Option<Scattered> {
        match *self {
            Scattering::Reflective(m) => {
                let wi = m.sample(sp.n, sp.wo, uc, u);
                let pdf = m.pdf(sp.n, sp.wo, wi);
                let cos = sp.n.dot(wi);
                if !(pdf > 0.0) || cos <= 0.0 || wi.dot(sp.ng) <= 0.0 {
                    return None;
                }
                let weight = m.eval(sp.n, sp.wo, wi) * (cos / pdf);
                Some(Scattered {
                    wi,
                    weight,
                    pdf,
                    delta: false,
                })
            }
            Scattering::Pbr(s) => {
                let d = s.sample(sp.n, sp.wo, uc, u)?;
                // Transmission is left out, as its light samples leave it out.
                if sp.n.dot(d.wi) <= 0.0 || d.wi.dot(sp.ng) <= 0.0 || !(d.pdf > 0.0) {
                    return None;
                }
                Some(Scattered {
                    wi: d.wi,
                    weight: d.weight,
                    pdf: d.pdf,
                    delta: d.delta,
                })
            }
            Scattering::Dielectric(m, n) => {
                let d = m.dielectric_sample(n, sp.wo, uc, u)?;
                if (d.wi.dot(sp.ng) > 0.0) == d.transmitted || !(d.pdf > 0.0) {
                    return None;
                }
                Some(Scattered {
                    wi: d.wi,
                    weight: d.weight,
                    pdf: d.pdf,
                    delta: d.delta,
                })
            }
        }
    }
}

impl DirectIntegrator {
    /// Light from `env` reflected (or transmitted) at `sp` toward the viewer: the mean of
    /// `samples` light samples and as many scattering samples, each weighed by the power
    /// heuristic against the other strategy's density. Shadow rays reach to infinity.
    pub(super) fn environment_lit(
        &self,
        scene: &Scene,
        ctx: &mut TraceContext,
        (sp, m): (&ShadingPoint, &Material),
        env: &EnvironmentLight,
    ) -> Vec3 {
        let scattering = if m.is_dielectric() {
            Scattering::Dielectric(m, if sp.front { sp.n } else { -sp.n })
        } else if m.brdf == crate::material::BrdfKind::Pbr {
            Scattering::Pbr(m.pbr_surface())
        } else {
            Scattering::Reflective(m)
        };
        let both_sides = m.is_dielectric();
        let mut batch = ShadowBatch::new();
        let mut sum = Vec3::ZERO;
        let mut k = 0;
        while k < self.samples {
            // Two rays per sample: a batch holds half as many samples.
            let end = self.samples.min(k + SHADOW_BATCH as u32 / 2);
            for k in k..end {
                let u = self.grid_point(k, ctx.sampler.next_2d());
                if let Some((s, shadow)) = environment_candidate(sp, env, u, both_sides) {
                    let (f, bsdf_pdf) = scattering.eval(sp, s.wi);
                    if f != Vec3::ZERO {
                        let w = power_heuristic(s.pdf, bsdf_pdf);
                        batch.push(shadow, f * s.radiance * (w / s.pdf));
                    }
                }
                let uc = ctx.sampler.next_f32();
                let u = self.grid_point(k, ctx.sampler.next_2d());
                if let Some(d) = scattering.sample(sp, uc, u) {
                    let w = if d.delta {
                        1.0
                    } else {
                        power_heuristic(d.pdf, env.pdf(d.wi))
                    };
                    batch.push(sp.spawn(d.wi), d.weight * env.radiance(d.wi) * w);
                }
            }
            batch.trace(scene, &mut ctx.rays, &mut sum);
            k = end;
        }
        sum / self.samples as f32
    }
}
