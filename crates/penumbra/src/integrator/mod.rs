//! Light transport algorithms: from a camera ray to the radiance it carries.

mod analytic;
mod direct;
pub(crate) mod lighting;
mod path;
mod whitted;

pub use analytic::AnalyticDirectIntegrator;
pub use direct::DirectIntegrator;
pub(crate) use lighting::ShadingPoint;
pub use path::{BatchScratch, PathIntegrator, PathState};
pub use whitted::WhittedIntegrator;

use crate::error::Result;
use crate::math::{Ray, Vec3};
use crate::scene::{IntegratorKind, Scene};

/// The integrator chosen for a scene; a closed set matched once per camera ray.
#[derive(Clone, Copy, Debug)]
pub enum Integrator {
    /// Whitted-style recursive ray tracing (`integrator raytracer`).
    Whitted(WhittedIntegrator),
    /// Closed-form diffuse direct lighting (`integrator analyticdirect`).
    AnalyticDirect(AnalyticDirectIntegrator),
    /// Monte Carlo direct lighting (`integrator direct`).
    Direct(DirectIntegrator),
    /// Path tracing (`integrator pathtracer`).
    Path(PathIntegrator),
}

impl Integrator {
    /// The integrator the scene's settings ask for.
    pub fn for_scene(scene: &Scene) -> Result<Integrator> {
        match scene.settings.integrator {
            IntegratorKind::Raytracer => Ok(Integrator::Whitted(WhittedIntegrator::new(
                scene.settings.max_depth,
                scene.settings.min_weight,
            ))),
            IntegratorKind::AnalyticDirect => {
                Ok(Integrator::AnalyticDirect(AnalyticDirectIntegrator))
            }
            IntegratorKind::Direct => Ok(Integrator::Direct(DirectIntegrator::new(
                scene.settings.light_samples,
                scene.settings.light_stratify,
            ))),
            IntegratorKind::PathTracer => {
                let s = &scene.settings;
                Ok(Integrator::Path(PathIntegrator::new(
                    s.max_depth,
                    s.nee,
                    s.russian_roulette.then_some(s.rr_depth),
                    s.importance_sampling,
                )))
            }
        }
    }

    /// Radiance arriving along `ray`.
    #[inline]
    pub fn radiance(&self, scene: &Scene, ray: &Ray, ctx: &mut TraceContext) -> Vec3 {
        match self {
            Integrator::Whitted(w) => w.radiance(scene, ray, ctx),
            Integrator::AnalyticDirect(a) => a.radiance(scene, ray, &mut ctx.rays),
            Integrator::Direct(d) => d.radiance(scene, ray, ctx),
            Integrator::Path(p) => p.radiance(scene, ray, ctx),
        }
    }
}

/// Per-thread state of tracing: ray counts and the shadow cache.
#[derive(Clone, Debug)]
pub struct TraceContext {
    /// Rays traced so far.
    pub rays: u64,
    /// Random numbers of the current sample (set per sample by the renderer).
    pub sampler: crate::sampling::Sampler,
    /// Per light: the (object, primitive) that last blocked a shadow ray toward it, tested
    /// first next time (neighbouring shadow rays are usually blocked by the same thing).
    shadow_cache: Vec<Option<(u32, u32)>>,
    use_cache: bool,
}

impl TraceContext {
    /// A context for `scene` (with its shadow cache on or off as the settings say).
    pub fn new(scene: &Scene) -> Self {
        TraceContext {
            rays: 0,
            sampler: crate::sampling::Sampler::default(),
            shadow_cache: vec![None; scene.lights.len()],
            use_cache: scene.settings.shadow_cache,
        }
    }

    /// Whether the shadow ray toward light `light` is blocked, using and updating the cache.
    #[inline]
    pub fn shadowed(&mut self, scene: &Scene, ray: &Ray, light: usize) -> bool {
        self.rays += 1;
        if !self.use_cache {
            return scene.occluded(ray);
        }
        if let Some((object, prim)) = self.shadow_cache[light] {
            if scene.prim_occludes(ray, object, prim) {
                return true;
            }
        }
        let found = scene.occluder(ray);
        if found.is_some() {
            self.shadow_cache[light] = found;
        }
        found.is_some()
    }
}
#[cfg(test)]
mod env_tests;
#[cfg(test)]
mod punctual_tests;
#[cfg(test)]
mod two_sided_tests;
