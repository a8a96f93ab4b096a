//! Light transport algorithms: from a camera ray to the radiance it carries.

mod whitted;

pub use whitted::WhittedIntegrator;

use crate::error::{Error, Result};
use crate::math::{Ray, Vec3};
use crate::scene::{IntegratorKind, Scene};

/// The integrator chosen for a scene; a closed set matched once per camera ray.
#[derive(Clone, Copy, Debug)]
pub enum Integrator {
    /// Whitted-style recursive ray tracing (`integrator raytracer`).
    Whitted(WhittedIntegrator),
}

impl Integrator {
    /// The integrator the scene's settings ask for, or an error naming what is not built yet.
    pub fn for_scene(scene: &Scene) -> Result<Integrator> {
        match scene.settings.integrator {
            IntegratorKind::Raytracer => Ok(Integrator::Whitted(WhittedIntegrator::new(
                scene.settings.max_depth,
            ))),
            other => Err(Error::Unsupported(format!(
                "integrator `{}` is not implemented yet (only `raytracer` is)",
                other.name()
            ))),
        }
    }

    /// Radiance arriving along `ray`; `rays` counts every ray traced.
    #[inline]
    pub fn radiance(&self, scene: &Scene, ray: &Ray, rays: &mut u64) -> Vec3 {
        match self {
            Integrator::Whitted(w) => w.radiance(scene, ray, rays),
        }
    }
}
