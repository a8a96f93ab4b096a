//! A render on the device with the scene's integrator's kernel: the scene's settings checked
//! and turned into [`GpuParams`], dispatches of a few samples per pixel each (each followed by
//! the features kernel's where AOVs are asked for, `aovs.rs`), and the f32 sums read back
//! into the library's [`Image`] and [`AovImage`], so that PNG/EXR output and gamma are the
//! CPU's.

use crate::adapter::{Gpu, Kernel};
use crate::aovs::AovBuffers;
use crate::error::{GpuError, Result};
use crate::integrators::{course_materials, GpuIntegrator};
use crate::layout::{GpuParams, NONE};
use crate::scene::SceneData;
use crate::trace::entry;
use crate::upload::{self, DeviceScene};
use penumbra::aov::AovImage;
use penumbra::camera::Camera;
use penumbra::film::Image;
use penumbra::math::Vec2;
use penumbra::render::RenderOptions;
use penumbra::sampling::PixelFilter;
use penumbra::scene::{ImportanceSampling, NextEventEstimation, Scene};
use std::time::Instant;

/// Path samples one dispatch takes at most (pixels x samples): short enough that no
/// dispatch runs long on a slow adapter (a watchdog, or lavapipe on two cores).
const SAMPLES_PER_DISPATCH: u64 = 1 << 20;

/// `maxdepth -1`: as the CPU's path tracer, a path is cut after this many bounces.
const UNLIMITED_BOUNCES: u32 = 1024;

/// What a GPU render did.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuStats {
    /// Camera samples taken.
    pub samples: u64,
    /// Seconds from the first dispatch to the read-back (not loading or uploading).
    pub seconds: f64,
    /// The adapter's name.
    pub adapter: String,
}

/// The camera as [`GpuParams`] has it: the pinhole ray's direction at raster (x, y) is
/// affine in (x, y) once scaled to unit length along the view axis (the image plane's
/// normal, not the centre pixel's ray, which a shifted screen window moves off the axis),
/// and so is its origin (constant but for the orthographic camera), so three rays of the CPU
/// camera give both exactly (up to rounding).
fn camera_params(scene: &Scene, p: &mut GpuParams) {
    let (w, h) = (scene.settings.width as f32, scene.settings.height as f32);
    let centre = Vec2::splat(0.5);
    let ray = |x: f32, y: f32| scene.camera.ray(x, y, centre);
    let view = -scene.camera.frame()[2];
    let along = |x: f32, y: f32| {
        let d = ray(x, y).dir;
        d / d.dot(view)
    };
    let c0 = along(0.0, 0.0);
    let cx = (along(w, 0.0) - c0) / w;
    let cy = (along(0.0, h) - c0) / h;
    let o0 = ray(0.0, 0.0).origin;
    if let Camera::Orthographic(_) = &scene.camera {
        p.eye = o0.to_array();
        p.origin_dx = ((ray(w, 0.0).origin - o0) / w).to_array();
        p.origin_dy = ((ray(0.0, h).origin - o0) / h).to_array();
    } else {
        p.eye = ray(0.5 * w, 0.5 * h).origin.to_array();
    }
    p.c0 = c0.to_array();
    p.cx = cx.to_array();
    p.cy = cy.to_array();
    p.view = view.to_array();
    p.lens_u = cx.normalize_or_zero().to_array();
    p.lens_v = (-cy).normalize_or_zero().to_array();
    if let Camera::ThinLens(t) = &scene.camera {
        let lens = t.lens();
        p.has_lens = 1;
        p.lens_radius = lens.aperture_radius;
        p.focus_distance = lens.focus_distance;
    }
}

/// The pixel filter as [`GpuParams`] has it: its kind and parameters, and for the Gaussian
/// and Mitchell filters the CPU's own sampling table.
fn filter_params(scene: &Scene, p: &mut GpuParams) {
    let f = scene.filter.filter();
    p.filter_radius = f.radius();
    p.filter_kind = match f {
        PixelFilter::Box { .. } => 0,
        PixelFilter::Tent { .. } => 1,
        PixelFilter::Gaussian { sigma, .. } => {
            p.filter_sigma = sigma;
            2
        }
        PixelFilter::Mitchell { b, c, .. } => {
            (p.filter_b, p.filter_c) = (b, c);
            3
        }
    };
    if let Some((cdf, integral)) = scene.filter.table() {
        p.filter_integral = integral;
        for (i, c) in cdf.iter().enumerate() {
            p.filter_cdf[i / 4][i % 4] = *c;
        }
    }
}

/// The environment as [`GpuParams`] has it: its kind, a constant's radiance, an image's
/// size, rotation and where its tables lie in the environment buffer.
fn environment_params(scene: &Scene, p: &mut GpuParams) {
    let Some(env) = &scene.environment else {
        return;
    };
    p.env_visible = scene.environment_visible as u32;
    p.env_rotation = env.rotation().to_array();
    if let Some(c) = env.constant_radiance() {
        p.env_kind = 1;
        p.env_constant = c.to_array();
    } else if let Some(image) = env.image() {
        p.env_kind = 2;
        (p.env_width, p.env_height) = (image.width as u32, image.height as u32);
        let [func, cdf, marginal_func, marginal_cdf] =
            crate::lights::environment_offsets(image.width, image.height).map(|o| o as u32);
        p.env_func_at = func;
        p.env_cdf_at = cdf;
        p.env_marginal_func_at = marginal_func;
        p.env_marginal_cdf_at = marginal_cdf;
        p.env_integral = image.distribution.integral();
    }
}

/// The parameters of a render of `scene` at `spp` with `seed` (the sample range is set per
/// dispatch).
fn params(scene: &Scene, data: &SceneData, spp: u32, seed: u64) -> GpuParams {
    let s = &scene.settings;
    let mut p = GpuParams {
        width: s.width,
        height: s.height,
        spp,
        seed_lo: seed as u32,
        seed_hi: (seed >> 32) as u32,
        max_bounces: if s.max_depth < 0 {
            UNLIMITED_BOUNCES
        } else {
            s.max_depth as u32
        },
        nee: match s.nee {
            NextEventEstimation::Off => 0,
            NextEventEstimation::On => 1,
            NextEventEstimation::Mis => 2,
        },
        roulette_from: if s.russian_roulette { s.rr_depth } else { NONE },
        sampling: match s.importance_sampling {
            ImportanceSampling::Hemisphere => 0,
            ImportanceSampling::Cosine => 1,
            ImportanceSampling::Brdf => 2,
        },
        emitter_count: data.emitters.len() as u32,
        punctual_count: data.punctual.len() as u32,
        split_environment: scene.light_split().environment(),
        split_not_emitters: 1.0 - scene.light_split().emitters(),
        light_samples: s.light_samples.max(1),
        light_stratify: s.light_stratify as u32,
        min_weight: s.min_weight,
        shutter: s.shutter,
        ..GpuParams::default()
    };
    filter_params(scene, &mut p);
    environment_params(scene, &mut p);
    camera_params(scene, &mut p);
    p
}

/// Checks that the GPU can render `scene` and flattens it ([`SceneData::from_scene`], without
/// the emitters for the ray tracer, which reads none): the work before a device is opened, so
/// that an unsupported scene fails first.
pub fn prepare(scene: &Scene) -> Result<SceneData> {
    match GpuIntegrator::of(scene) {
        GpuIntegrator::Whitted => SceneData::from_scene_unlit(scene),
        _ => SceneData::from_scene(scene),
    }
}

/// Renders `scene`, flattened as `data` ([`prepare`]), with its integrator's kernel on `gpu`:
/// `options.spp` (or the scene's) samples per pixel, random numbers keyed by (pixel, sample,
/// dimension) and `options.seed`, so that on one adapter and driver the image depends on
/// those alone, with the AOVs of `options.aovs` beside it. `progress(done, total)` is called
/// after each dispatch with samples per pixel done.
pub fn render(
    gpu: &Gpu,
    scene: &Scene,
    data: SceneData,
    options: &RenderOptions,
    progress: &dyn Fn(u32, u32),
) -> Result<(AovImage, GpuStats)> {
    if options.adaptive.is_some() {
        return Err(GpuError::Unsupported("adaptive sampling".into()));
    }
    let integrator = GpuIntegrator::of(scene);
    let spp = options.spp(scene);
    let (width, height) = (scene.settings.width, scene.settings.height);
    let pixels = width as u64 * height as u64;
    let base = GpuParams {
        aovs: !options.aovs.is_empty() as u32,
        ..params(scene, &data, spp, options.seed)
    };
    let limits = gpu.limits();
    let groups = (width.div_ceil(8), height.div_ceil(8));
    let max_groups = limits.max_compute_workgroups_per_dimension;
    if groups.0 > max_groups || groups.1 > max_groups {
        return Err(GpuError::TooLarge {
            what: "the image",
            needed: groups.0.max(groups.1) as u64 * 8,
            limit_name: "max_compute_workgroups_per_dimension (x 8 pixels)",
            limit: max_groups as u64 * 8,
        });
    }
    let accum_bytes = pixels * 16;
    upload::check_size(gpu, "the image's accumulator", accum_bytes)?;
    let materials = upload::storage(gpu, "materials", bytemuck::cast_slice(&data.materials))?;
    let emitters = upload::storage(gpu, "emitters", bytemuck::cast_slice(&data.emitters))?;
    let environment = upload::storage(
        gpu,
        "the environment map",
        bytemuck::cast_slice(&data.environment),
    )?;
    let normals = upload::storage(gpu, "vertex normals", bytemuck::cast_slice(&data.normals))?;
    let punctual = upload::storage(gpu, "punctual lights", bytemuck::cast_slice(&data.punctual))?;
    let t = &data.texturing;
    let texturing = upload::storage(gpu, "textures", bytemuck::cast_slice(&t.words))?;
    let texels = upload::storage(gpu, "texture texels", bytemuck::cast_slice(&t.texels))?;
    let scene_buffers = DeviceScene::new(gpu, data)?;
    let accum = upload::output(gpu, "the image's accumulator", accum_bytes)?;
    let aovs = AovBuffers::new(gpu, options.aovs, pixels)?;
    let uniform = gpu.scoped("allocating parameters", || {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("parameters"),
            size: std::mem::size_of::<GpuParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    })?;
    let course = upload::storage(
        gpu,
        "the course's material terms",
        bytemuck::cast_slice(&course_materials(scene)),
    )?;
    // Every kernel's bindings, in binding order: one list for the layout and the group, so
    // that a kernel may leave some unused (the ray tracer reads no emitters).
    let bindings = [
        (&scene_buffers.nodes, Binding::Read),
        (&scene_buffers.prims, Binding::Read),
        (&uniform, Binding::Uniform),
        (&materials, Binding::Read),
        (&emitters, Binding::Read),
        (&environment, Binding::Read),
        (&accum, Binding::ReadWrite),
        (&normals, Binding::Read),
        (&punctual, Binding::Read),
        (&course, Binding::Read),
        (&texturing, Binding::Read),
        (&texels, Binding::Read),
        (&scene_buffers.motions, Binding::Read),
        (&aovs.squares, Binding::ReadWrite),
        (&aovs.features, Binding::ReadWrite),
    ];
    let kinds: Vec<Binding> = bindings.iter().map(|b| b.1).collect();
    let motion = !scene_buffers.data.motions.is_empty();
    let (pipeline, layout) = gpu.kernel(integrator.label(), motion, || {
        kernel_pipeline(gpu, integrator, "render", &kinds, motion)
    })?;
    // Any integrator's source holds the features kernel; the path tracer's serves them all.
    let features = match aovs.wanted() {
        true => Some(gpu.kernel("features", motion, || {
            kernel_pipeline(gpu, GpuIntegrator::Path, "features", &kinds, motion)
        })?),
        false => None,
    };
    let bind = gpu.scoped("binding the scene", || {
        let entries: Vec<_> = (0u32..)
            .zip(&bindings)
            .map(|(i, (buffer, _))| entry(i, buffer))
            .collect();
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(integrator.label()),
            layout: &layout,
            entries: &entries,
        })
    })?;
    let per_dispatch = (SAMPLES_PER_DISPATCH / pixels.max(1)).clamp(1, spp as u64) as u32;
    let start = Instant::now();
    let mut done = 0;
    while done < spp {
        let count = per_dispatch.min(spp - done);
        let p = GpuParams {
            sample_start: done,
            sample_count: count,
            ..base
        };
        gpu.scoped("rendering", || {
            gpu.queue.write_buffer(&uniform, 0, bytemuck::bytes_of(&p));
            upload::dispatch(gpu, &pipeline, &bind, groups);
            if let Some((features, _)) = &features {
                upload::dispatch(gpu, features, &bind, groups);
            }
        })?;
        gpu.wait("rendering")?;
        done += count;
        progress(done, spp);
    }
    let bytes = upload::read_back(gpu, &accum, accum_bytes)?;
    let seconds = start.elapsed().as_secs_f64();
    let sums: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
    let n = spp as f32;
    let values: Vec<f32> = sums
        .iter()
        .flat_map(|s| [s[0] / n, s[1] / n, s[2] / n])
        .collect();
    let beauty = Image::from_interleaved(width, height, &values);
    let sums: Vec<[f64; 3]> = sums
        .iter()
        .map(|s| [0, 1, 2].map(|c| s[c] as f64))
        .collect();
    let image = aovs.resolve(gpu, &scene_buffers.data, beauty, &sums, spp)?;
    Ok((
        image,
        GpuStats {
            samples: pixels * spp as u64,
            seconds,
            adapter: gpu.adapter.name.clone(),
        },
    ))
}

/// How a kernel reads one of its buffers.
#[derive(Clone, Copy, Debug)]
enum Binding {
    /// A read-only storage buffer.
    Read,
    /// The read-write accumulator.
    ReadWrite,
    /// The parameters.
    Uniform,
}

/// The compute pipeline of entry point `entry` of `integrator`'s kernel with an explicit
/// layout of `bindings` (binding i the i-th), for scenes with moving objects or without:
/// wgpu's layout from the shader would hold only what the kernel reads, and each integrator
/// reads a different part of the scene.
fn kernel_pipeline(
    gpu: &Gpu,
    integrator: GpuIntegrator,
    entry: &str,
    bindings: &[Binding],
    motion: bool,
) -> Result<Kernel> {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = (0u32..)
        .zip(bindings)
        .map(|(binding, kind)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: match kind {
                    Binding::Read => wgpu::BufferBindingType::Storage { read_only: true },
                    Binding::ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                    Binding::Uniform => wgpu::BufferBindingType::Uniform,
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    let (group, layout) = gpu.scoped("compiling the kernels", || {
        let group = gpu
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(integrator.label()),
                entries: &entries,
            });
        let layout = gpu
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(integrator.label()),
                bind_group_layouts: &[Some(&group)],
                immediate_size: 0,
            });
        (group, layout)
    })?;
    let pipeline = upload::pipeline(
        gpu,
        integrator.label(),
        &integrator.kernel(),
        entry,
        Some(&layout),
        motion,
    )?;
    Ok((pipeline, group))
}
