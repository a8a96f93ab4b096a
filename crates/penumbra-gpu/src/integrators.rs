//! The integrators the GPU runs, a kernel each (every integrator of the CPU): which one a scene
//! asks for, its kernel's source, and the course's material terms that the ray tracer and
//! `analyticdirect` read.
//!
//! Every kernel is `common.wgsl`, the integrator's own file (its `radiance`) and the shared
//! files after it (records, the camera and entry point, sampling, materials, lights, the
//! environment, textures and see-through surfaces): separate kernels rather than one switched by a uniform, so that each is
//! compiled with only its own loop's private memory (the ray tracer's branch stack stays out
//! of the path tracer's registers).

use crate::layout::GpuCourseMaterial;
use penumbra::scene::{IntegratorKind, Scene};

/// What every integrator's kernel shares after `common.wgsl` and its own file.
const SHARED: &str = concat!(
    include_str!("kernels/records.wgsl"),
    "\n",
    include_str!("kernels/camera.wgsl"),
    "\n",
    include_str!("kernels/sampling.wgsl"),
    "\n",
    include_str!("kernels/materials.wgsl"),
    "\n",
    include_str!("kernels/dielectric.wgsl"),
    "\n",
    include_str!("kernels/pbr.wgsl"),
    "\n",
    include_str!("kernels/lights.wgsl"),
    "\n",
    include_str!("kernels/shape_lights.wgsl"),
    "\n",
    include_str!("kernels/environment.wgsl"),
    "\n",
    include_str!("kernels/textures.wgsl"),
    "\n",
    include_str!("kernels/surface_textures.wgsl"),
    "\n",
    include_str!("kernels/normal_maps.wgsl"),
    "\n",
    include_str!("kernels/see_through.wgsl"),
    "\n",
    include_str!("kernels/features.wgsl"),
);

/// An integrator of the GPU backend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GpuIntegrator {
    /// `integrator pathtracer` (`kernels/path.wgsl`).
    Path,
    /// `integrator raytracer`, the course's recursive ray tracer (`kernels/whitted.wgsl`).
    Whitted,
    /// `integrator direct`, Monte Carlo direct lighting (`kernels/direct.wgsl`).
    Direct,
    /// `integrator analyticdirect`, closed-form direct lighting (`kernels/analytic.wgsl`).
    AnalyticDirect,
}

impl GpuIntegrator {
    /// The integrator `scene` asks for.
    pub fn of(scene: &Scene) -> GpuIntegrator {
        match scene.settings.integrator {
            IntegratorKind::PathTracer => GpuIntegrator::Path,
            IntegratorKind::Raytracer => GpuIntegrator::Whitted,
            IntegratorKind::AnalyticDirect => GpuIntegrator::AnalyticDirect,
            IntegratorKind::Direct => GpuIntegrator::Direct,
        }
    }

    /// The kernel's name in messages.
    pub fn label(self) -> &'static str {
        match self {
            GpuIntegrator::Path => "path",
            GpuIntegrator::Whitted => "raytracer",
            GpuIntegrator::Direct => "direct",
            GpuIntegrator::AnalyticDirect => "analyticdirect",
        }
    }

    /// The kernel's source after `common.wgsl` (which [`crate::upload::pipeline`] puts
    /// first): the integrator's file, then the shared ones.
    pub fn kernel(self) -> String {
        let own = match self {
            GpuIntegrator::Path => include_str!("kernels/path.wgsl"),
            GpuIntegrator::Whitted => include_str!("kernels/whitted.wgsl"),
            GpuIntegrator::Direct => include_str!("kernels/direct.wgsl"),
            GpuIntegrator::AnalyticDirect => include_str!("kernels/analytic.wgsl"),
        };
        format!("{own}\n{SHARED}")
    }
}

/// The course's terms of every material of `scene`, at the CPU's indices, and a black one
/// after them for parallelogram lights (as [`crate::scene::SceneData::materials`]).
pub fn course_materials(scene: &Scene) -> Vec<GpuCourseMaterial> {
    let mut out: Vec<GpuCourseMaterial> = scene
        .materials
        .iter()
        .map(|m| GpuCourseMaterial {
            ambient: m.ambient.to_array(),
            shininess: m.shininess,
            emission: m.emission.to_array(),
            ior: m.ior,
            diffuse: m.diffuse.to_array(),
            specular: m.specular.to_array(),
            transmission: m.transmission.to_array(),
            ..GpuCourseMaterial::default()
        })
        .collect();
    out.push(GpuCourseMaterial::default());
    out
}
