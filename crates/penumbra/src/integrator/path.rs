use super::lighting::{power_heuristic, sample_one_emitter, shade, ShadingPoint};
use super::TraceContext;
use crate::material::Material;
use crate::math::{Ray, Vec3};
use crate::sampling::warp::{
    cosine_hemisphere, to_world, uniform_hemisphere, UNIFORM_HEMISPHERE_PDF,
};
use crate::scene::SurfaceInteraction;
use crate::scene::{ImportanceSampling, NextEventEstimation, Scene};
use std::f32::consts::FRAC_1_PI;

/// `integrator pathtracer`: Monte Carlo path tracing with the course's options.
///
/// Depth: `maxdepth` N bounds the number of reflections a light path makes before reaching the
/// camera. Emitters seen directly count 0; light found by next event estimation at the k-th
/// hit counts k; an emitter hit by the ray leaving the k-th hit counts k. So NEE off, on and
/// MIS estimate the same image for any N. `maxdepth -1` is unbounded (Russian roulette ends
/// paths; a path is cut after 1024 bounces all the same).
///
/// Dielectrics (materials with `transmission`) always sample their own scattering function,
/// whatever `importancesampling` says. A smooth one's vertex is a delta bounce: no next event
/// estimation there, and an emitter that the ray leaving it hits counts with full weight
/// under NEE on and MIS (as for camera rays); so that this light (which counts k at the k-th
/// hit) is not lost under NEE on, a delta vertex spawns its ray up to k = N. At rough
/// dielectrics next event estimation samples lights on both sides. Russian roulette looks
/// at the throughput with the radiance scaling of refractions (1/eta^2) undone, as pbrt-v4.
#[derive(Clone, Copy, Debug)]
pub struct PathIntegrator {
    max_bounces: u32,
    nee: NextEventEstimation,
    /// With Russian roulette: the first bounce it may end.
    roulette_from: Option<u32>,
    sampling: ImportanceSampling,
}

const UNLIMITED: u32 = 1024;

impl PathIntegrator {
    /// From the scene's settings.
    pub fn new(
        max_depth: i32,
        nee: NextEventEstimation,
        roulette_from: Option<u32>,
        sampling: ImportanceSampling,
    ) -> Self {
        let max_bounces = if max_depth < 0 {
            UNLIMITED
        } else {
            max_depth as u32
        };
        PathIntegrator {
            max_bounces,
            nee,
            roulette_from,
            sampling,
        }
    }

    /// Density of this integrator's direction sampling.
    #[inline]
    fn direction_pdf(&self, m: &crate::material::Material, sp: &ShadingPoint, wi: Vec3) -> f32 {
        match self.sampling {
            ImportanceSampling::Hemisphere => {
                if sp.n.dot(wi) > 0.0 {
                    UNIFORM_HEMISPHERE_PDF
                } else {
                    0.0
                }
            }
            ImportanceSampling::Cosine => sp.n.dot(wi).max(0.0) * FRAC_1_PI,
            ImportanceSampling::Brdf => m.pdf(sp.n, sp.wo, wi),
        }
    }

    /// Radiance along `ray`.
    pub fn radiance(&self, scene: &Scene, camera_ray: &Ray, ctx: &mut TraceContext) -> Vec3 {
        let mut l = Vec3::ZERO;
        let mut beta = Vec3::ONE;
        let mut ray = *camera_ray;
        // Density of the direction that produced `ray` (for MIS at an emitter it hits).
        let mut prev_pdf = 0.0f32;
        // The ray left a delta lobe (smooth dielectric): no light sampling could find it.
        let mut prev_delta = false;
        // Product of eta'^2 over refractions: `beta * eta_scale` is free of radiance scaling.
        let mut eta_scale = 1.0f32;
        let mut vertex = 1u32;
        loop {
            ctx.rays += 1;
            let Some(hit) = scene.intersect(&ray) else {
                break;
            };
            let si = scene.surface(&ray, &hit);
            if let Some(ei) = si.emitter {
                let e = &scene.emitters[ei as usize];
                let le = e.radiance_toward(si.ng, -ray.dir);
                let weight = if vertex == 1 || prev_delta {
                    1.0
                } else {
                    match self.nee {
                        NextEventEstimation::Off => 1.0,
                        NextEventEstimation::On => 0.0,
                        NextEventEstimation::Mis => power_heuristic(
                            prev_pdf,
                            e.pdf_from(ray.origin, si.p, si.ng)
                                * scene.emitter_probability(ei as usize),
                        ),
                    }
                };
                l += beta * le * weight;
            }
            let m = *scene.material(&si);
            if m.is_dielectric() {
                let next = self.dielectric_vertex(
                    scene,
                    ctx,
                    (&m, &si, &ray, vertex),
                    (&mut beta, &mut eta_scale, &mut l),
                );
                let Some((next, pdf, delta)) = next else {
                    break;
                };
                ray = next;
                prev_pdf = pdf;
                prev_delta = delta;
                vertex += 1;
                continue;
            }
            if m.diffuse == Vec3::ZERO && m.specular == Vec3::ZERO {
                break;
            }
            let sp = ShadingPoint::new(&si, &ray);
            if vertex <= self.max_bounces && self.nee != NextEventEstimation::Off {
                if let Some(s) = sample_one_emitter(scene, ctx, &sp, false) {
                    let w = if self.nee == NextEventEstimation::Mis {
                        power_heuristic(s.pdf, self.direction_pdf(&m, &sp, s.wi))
                    } else {
                        1.0
                    };
                    l += beta * shade(&m, &sp, &s) * w;
                }
            }
            let spawn_limit = if self.nee == NextEventEstimation::On {
                self.max_bounces.saturating_sub(1)
            } else {
                self.max_bounces
            };
            if vertex > spawn_limit {
                break;
            }
            if !self.survives_roulette(ctx, vertex, &mut beta, eta_scale) {
                break;
            }
            let u = ctx.sampler.next_2d();
            let wi = match self.sampling {
                ImportanceSampling::Hemisphere => to_world(sp.n, uniform_hemisphere(u)),
                ImportanceSampling::Cosine => to_world(sp.n, cosine_hemisphere(u)),
                ImportanceSampling::Brdf => m.sample(sp.n, sp.wo, ctx.sampler.next_f32(), u),
            };
            let pdf = self.direction_pdf(&m, &sp, wi);
            let cos = sp.n.dot(wi);
            if !(pdf > 0.0) || cos <= 0.0 || wi.dot(sp.ng) <= 0.0 {
                break;
            }
            beta *= m.eval(sp.n, sp.wo, wi) * (cos / pdf);
            if beta == Vec3::ZERO || !beta.is_finite() {
                break;
            }
            prev_pdf = pdf;
            prev_delta = false;
            ray = sp.spawn(wi);
            vertex += 1;
        }
        l
    }

    /// Russian roulette on the bounce that leaves the `vertex`-th hit (bounce `vertex`), if
    /// roulette is on from that bounce: continues with p = min(max(beta eta_scale), 1) and
    /// divides `beta` by p; false when the path ends.
    #[inline]
    fn survives_roulette(
        &self,
        ctx: &mut TraceContext,
        vertex: u32,
        beta: &mut Vec3,
        eta_scale: f32,
    ) -> bool {
        if self.roulette_from.is_none_or(|from| vertex < from) {
            return true;
        }
        let p = (*beta * eta_scale).max_element().min(1.0);
        if !(ctx.sampler.next_f32() < p) {
            return false;
        }
        *beta /= p;
        true
    }

    /// A vertex on a dielectric: next event estimation (rough ones only, toward lights on
    /// both sides), then the scattered ray, with its density and whether it left a delta lobe;
    /// `None` when the path ends here.
    fn dielectric_vertex(
        &self,
        scene: &Scene,
        ctx: &mut TraceContext,
        (m, si, ray, vertex): (&Material, &SurfaceInteraction, &Ray, u32),
        (beta, eta_scale, l): (&mut Vec3, &mut f32, &mut Vec3),
    ) -> Option<(Ray, f32, bool)> {
        let sp = ShadingPoint::new(si, ray);
        // The outward shading normal: the dielectric's inside is behind it.
        let n = if sp.front { sp.n } else { -sp.n };
        let delta = m.is_delta_dielectric();
        if !delta && vertex <= self.max_bounces && self.nee != NextEventEstimation::Off {
            // Shading and geometric normals must agree on the side (no leaks).
            if let Some(s) = sample_one_emitter(scene, ctx, &sp, true)
                .filter(|s| (n.dot(s.wi) > 0.0) == (si.ng.dot(s.wi) > 0.0))
            {
                let w = if self.nee == NextEventEstimation::Mis {
                    power_heuristic(s.pdf, m.dielectric_pdf(n, sp.wo, s.wi))
                } else {
                    1.0
                };
                let f = m.dielectric_eval(n, sp.wo, s.wi);
                *l += *beta * f * s.radiance * (n.dot(s.wi).abs() / s.pdf * w);
            }
        }
        let spawn_limit = if self.nee == NextEventEstimation::On && !delta {
            self.max_bounces.saturating_sub(1)
        } else {
            self.max_bounces
        };
        if vertex > spawn_limit {
            return None;
        }
        if !self.survives_roulette(ctx, vertex, beta, *eta_scale) {
            return None;
        }
        let u = ctx.sampler.next_2d();
        let s = m.dielectric_sample(n, sp.wo, ctx.sampler.next_f32(), u)?;
        // Reflections stay on the viewer's side of the geometry, refractions cross it.
        if (s.wi.dot(sp.ng) > 0.0) == s.transmitted || !(s.pdf > 0.0) {
            return None;
        }
        *beta *= s.weight;
        *eta_scale *= s.eta * s.eta;
        if *beta == Vec3::ZERO || !beta.is_finite() {
            return None;
        }
        Some((sp.spawn(s.wi), s.pdf, s.delta))
    }
}
