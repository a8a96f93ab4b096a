//! A render on the device with the scene's integrator's kernel: the scene's settings checked
//! and turned into [`GpuParams`], the scene uploaded and its samples dispatched a few per
//! pixel at a time (`session.rs`), and the f32 sums read back into the library's
//! [`penumbra::film::Image`] and [`AovImage`], so that PNG/EXR output and gamma are the CPU's.

use crate::adapter::Gpu;
use crate::checkpoint::GpuCheckpoint;
use crate::error::Result;
use crate::integrators::GpuIntegrator;
use crate::layout::{GpuParams, NONE};
use crate::scene::SceneData;
use crate::session::{GpuProgressive, GpuScene};
use penumbra::aov::AovImage;
use penumbra::camera::Camera;
use penumbra::math::Vec2;
use penumbra::render::{RenderId, RenderOptions};
use penumbra::sampling::PixelFilter;
use penumbra::scene::{ImportanceSampling, NextEventEstimation, Scene};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// `maxdepth -1`: as the CPU's path tracer, a path is cut after this many bounces.
const UNLIMITED_BOUNCES: u32 = 1024;

/// A render's dispatches are sized to about this time: a stop asked for (a time limit,
/// Ctrl-C) waits for at most one, and none runs into a watchdog; the split changes no bit
/// of the image (`session.rs`).
const DISPATCH_TIME: Duration = Duration::from_millis(100);

/// When a render may stop before its spp: checked after each whole sample (at least two are
/// taken, or the spp if fewer), so that the image is the mean of whole samples.
#[derive(Clone, Copy, Debug, Default)]
pub struct StopWhen<'a> {
    /// Stop once this time has passed since the first dispatch.
    pub time_limit: Option<Duration>,
    /// Stop once this is set (Ctrl-C).
    pub interrupt: Option<&'a AtomicBool>,
}

/// What a GPU render did.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuStats {
    /// Samples per pixel taken (fewer than asked where the render was stopped).
    pub spp: u32,
    /// Camera samples taken.
    pub samples: u64,
    /// Seconds from the first dispatch to the read-back (not loading or uploading).
    pub seconds: f64,
    /// The adapter's name.
    pub adapter: String,
    /// Under adaptive sampling, the fraction of pixels that stopped.
    pub converged: Option<f64>,
    /// Camera samples in the image (with those of a checkpoint it resumed).
    pub samples_in: u64,
}

impl GpuStats {
    /// The image's samples per pixel on average (`width` x `height` pixels).
    pub fn mean_spp(&self, width: u32, height: u32) -> f64 {
        self.samples_in as f64 / (width as f64 * height as f64).max(1.0)
    }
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
pub(crate) fn params(scene: &Scene, data: &SceneData, spp: u32, seed: u64) -> GpuParams {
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
        camera_cone: [scene.camera_cone().width, scene.camera_cone().spread],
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
/// after each whole sample with samples per pixel done.
pub fn render(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    data: SceneData,
    options: &RenderOptions,
    progress: &dyn Fn(u32, u32),
) -> Result<(AovImage, GpuStats)> {
    render_until(gpu, scene, data, options, progress, StopWhen::default())
}

/// [`render`], stopped early where `stop` says: the image is then the mean of the whole
/// samples taken (`GpuStats::spp` of them, two at least), the render at that spp, bit for
/// bit (the samples do not depend on the render's spp but for one, which goes through the
/// pixels' centres).
pub fn render_until(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    data: SceneData,
    options: &RenderOptions,
    progress: &dyn Fn(u32, u32),
    stop: StopWhen,
) -> Result<(AovImage, GpuStats)> {
    let r = render_checkpointed(
        gpu,
        scene,
        data,
        options,
        progress,
        stop,
        Default::default(),
    )?;
    Ok((r.image, r.stats))
}

/// Where a render saves itself as it goes, and what it goes on from.
#[derive(Debug, Default)]
pub struct Checkpointing<'a> {
    /// Where the render saves its state, after whole samples, `every` apart, until it is
    /// complete.
    pub save_to: Option<&'a Path>,
    /// Time between saves (zero: after every dispatch of whole samples).
    pub every: Duration,
    /// A checkpoint of this render to go on from (the caller checks that it is this one's:
    /// [`GpuCheckpoint::check`]).
    pub resume: Option<GpuCheckpoint>,
}

/// A GPU render, complete or stopped.
#[derive(Debug)]
pub struct GpuRendered {
    /// The mean of the whole samples taken, with the AOVs asked for.
    pub image: AovImage,
    /// What the render did (its samples and seconds this run's, its spp all of them).
    pub stats: GpuStats,
    /// The render's state where it stopped before its spp (a checkpoint to go on from).
    pub unfinished: Option<GpuCheckpoint>,
}

/// [`render_until`], going on from a checkpoint and saving its own as `checkpoints` says: on
/// one adapter and driver, a render stopped and resumed any number of times ends with the
/// image of one never stopped, bit for bit.
pub fn render_checkpointed(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    data: SceneData,
    options: &RenderOptions,
    progress: &dyn Fn(u32, u32),
    stop: StopWhen,
    checkpoints: Checkpointing,
) -> Result<GpuRendered> {
    let uploaded = GpuScene::upload(gpu.clone(), scene, data)?;
    let mut run = GpuProgressive::new(&uploaded, scene, options)?.with_dispatch_time(DISPATCH_TIME);
    if let Some(c) = &checkpoints.resume {
        run.resume(c)?;
        progress(run.samples_done(), run.spp());
    }
    // Hashed once, at the first save (a large mesh takes a while).
    let (spp, id) = (run.spp(), std::cell::OnceCell::new());
    let id = || *id.get_or_init(|| RenderId::new(scene, spp, options.seed));
    let start = Instant::now();
    let mut saved = start;
    let stopped = || {
        stop.time_limit.is_some_and(|t| start.elapsed() >= t)
            || stop.interrupt.is_some_and(|i| i.load(Ordering::Relaxed))
    };
    loop {
        // Two samples at least, so that a stopped render is the render at its samples (one
        // goes through the pixels' centres).
        let enough = run.samples_done() >= run.spp().min(2) && stopped();
        if run.is_complete() || enough {
            break;
        }
        run.run_whole_samples()?;
        progress(run.samples_done(), run.spp());
        if let Some(path) = checkpoints.save_to {
            if !run.is_complete() && saved.elapsed() >= checkpoints.every {
                run.checkpoint(id())?.write(path)?;
                saved = Instant::now();
            }
        }
    }
    let unfinished = match run.is_complete() {
        true => None,
        false => Some(run.checkpoint(id())?),
    };
    Ok(GpuRendered {
        image: run.aov_image()?,
        stats: GpuStats {
            seconds: start.elapsed().as_secs_f64(),
            ..run.stats()
        },
        unfinished,
    })
}
