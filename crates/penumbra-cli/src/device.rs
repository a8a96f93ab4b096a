//! `--device gpu|cpu|auto` of `render` and `info --adapters`: where a render runs, and the
//! GPU render (crates/penumbra-gpu) with its checkpoints and its fallback to the CPU under
//! `auto`.

use crate::checkpoints::{CheckpointArgs, Ended};
use crate::Failure;
use clap::ValueEnum;
use penumbra::aov::AovImage;
use penumbra::render::{RenderId, Stop};
use penumbra::{RenderOptions, Scene};
use penumbra_gpu::scene::SceneData;
use penumbra_gpu::{
    AdapterPolicy, Checkpointing, Gpu, GpuCheckpoint, GpuError, GpuJob, Placement, StopWhen,
};
use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Duration;

/// Where `penumbra render` runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum Device {
    /// The CPU renderer (every feature).
    #[default]
    Cpu,
    /// The GPU backend: a hardware adapter if there is one, else a CPU Vulkan adapter
    /// (lavapipe); a scene it cannot render is an error.
    Gpu,
    /// A hardware GPU where the scene allows it, else the CPU (with a message saying why).
    Auto,
}

impl From<Device> for penumbra_gpu::Device {
    fn from(d: Device) -> Self {
        match d {
            Device::Cpu => penumbra_gpu::Device::Cpu,
            Device::Gpu => penumbra_gpu::Device::Gpu,
            Device::Auto => penumbra_gpu::Device::Auto,
        }
    }
}

/// The GPU job for `device`, or `None` for the CPU: with `gpu`, whatever the GPU cannot do
/// is an error; with `auto`, a message and the CPU. `cpu_only` names the flags given that
/// only the CPU renderer has.
pub fn prepare(
    device: Device,
    scene: &Scene,
    cpu_only: &[&str],
) -> Result<Option<GpuJob>, Failure> {
    let placed = penumbra_gpu::place(device.into(), scene, cpu_only).map_err(|e| match e {
        GpuError::Unsupported(_) => Failure::input(e),
        e => Failure::render(e),
    })?;
    match placed {
        Placement::Gpu(job) => Ok(Some(*job)),
        Placement::Cpu { fallback } => {
            if let Some(why) = fallback {
                eprintln!("penumbra: --device auto: {why}; rendering on the CPU");
            }
            Ok(None)
        }
    }
}

/// How a GPU render is run: its time limit and checkpoint flags (checked, `every` their
/// interval), the image's path (beside which Ctrl-C saves a checkpoint without one), and
/// whether to print progress.
pub struct GpuRun<'a> {
    pub time_limit: Option<Duration>,
    pub every: Duration,
    pub flags: &'a CheckpointArgs,
    pub out_path: &'a Path,
    pub quiet: bool,
}

/// Renders `job` as `run` says and returns the image with its AOVs, how it ended (after the
/// time limit, at Ctrl-C, where a second one exits at once, or complete; an unfinished one
/// saved where [`CheckpointArgs::save_path`] says) and its closing line. A checkpoint to
/// resume is read and checked before the render (errors [`GpuError::Checkpoint`]).
pub fn render(
    job: GpuJob,
    scene: &Scene,
    options: &RenderOptions,
    run: &GpuRun,
) -> Result<(AovImage, Ended, String), GpuError> {
    let resume = match &run.flags.resume {
        Some(path) => Some(resumed(path, &job, scene, options, run.quiet)?),
        None => None,
    };
    // Drawn only on a terminal, as the CPU's progress bar.
    let show = !run.quiet && std::io::stderr().is_terminal();
    let progress = |done: u32, total: u32| {
        if show {
            eprint!("\rGPU: {done} of {total} spp");
        }
    };
    let interrupted = crate::interrupt_flag("a checkpoint and the image so far");
    let stop = StopWhen {
        time_limit: run.time_limit,
        interrupt: Some(&interrupted),
    };
    let checkpoints = Checkpointing {
        save_to: run.flags.checkpoint.as_deref(),
        every: run.every,
        resume,
    };
    let r = job.render(scene, options, &progress, stop, checkpoints)?;
    if show {
        eprintln!();
    }
    let how = match (&r.unfinished, interrupted.load(Ordering::SeqCst)) {
        (None, _) => Stop::Complete,
        (Some(_), true) => Stop::Cancelled,
        (Some(_), false) => Stop::TimeLimit,
    };
    let checkpoint = run.flags.save_path(how, run.out_path);
    if let (Some(state), Some(path)) = (&r.unfinished, &checkpoint) {
        state.write(path)?;
    }
    let (image, stats) = (r.image, r.stats);
    let (width, height) = (image.beauty.width, image.beauty.height);
    let converged = match stats.converged {
        Some(fraction) => format!(
            " ({:.1} % of pixels converged, {:.1} spp on average)",
            100.0 * fraction,
            stats.mean_spp(width, height)
        ),
        None => String::new(),
    };
    let line = format!(
        "rendered {width}x{height} on {} in {:.3} s: {:.2} Msamples/s{converged}",
        stats.adapter,
        stats.seconds,
        stats.samples as f64 * 1e-6 / stats.seconds.max(1e-9)
    );
    let ended = Ended {
        how,
        checkpoint,
        spp_done: stats.spp,
        converged: stats.converged,
    };
    Ok((image, ended, line))
}

/// The GPU checkpoint at `path`, checked to be of this render; a note where another adapter
/// or driver wrote it (the image is then the same in expectation, not bit for bit).
fn resumed(
    path: &Path,
    job: &GpuJob,
    scene: &Scene,
    options: &RenderOptions,
    quiet: bool,
) -> Result<GpuCheckpoint, GpuError> {
    let c = GpuCheckpoint::read(path)?;
    let want = RenderId::new(scene, options.spp(scene), options.seed);
    c.check(
        &path.display().to_string(),
        &want,
        options.aovs,
        options.adaptive,
    )?;
    let adapter = &job.device().adapter;
    if !quiet && (c.adapter != adapter.name || c.driver != adapter.driver) {
        eprintln!(
            "penumbra: note: {} was written on {} ({}), this render runs on {} ({}): the \
             image is the same in expectation, not bit for bit",
            path.display(),
            c.adapter,
            c.driver,
            adapter.name,
            adapter.driver
        );
    }
    Ok(c)
}

/// `penumbra info --adapters`: every adapter wgpu finds, and which one each device choice
/// would take.
pub fn print_adapters() {
    let found = penumbra_gpu::list_adapters();
    if found.is_empty() {
        println!("adapters    none (no Vulkan, Metal or DX12 driver found; on Debian: scripts/install-vulkan.sh)");
        return;
    }
    for (i, a) in found.iter().enumerate() {
        println!("adapter {i}   {a}");
    }
    let wanted = std::env::var(penumbra_gpu::adapter::ADAPTER_ENV).ok();
    for (name, policy) in [
        ("gpu", AdapterPolicy::AnyPreferHardware),
        ("auto", AdapterPolicy::HardwareOnly),
    ] {
        match penumbra_gpu::adapter::choose_adapter(&found, policy, wanted.as_deref()) {
            Ok(i) => println!("--device {name:<4} adapter {i} ({})", found[i].name),
            Err(e) => println!("--device {name:<4} {e}"),
        }
    }
}

/// `penumbra bench --device gpu`: nearest-hit Mrays/s of the GPU backend on `mesh` for each
/// named ray set, timed from the rays' upload to the hits' read-back (the kernel compiled
/// and the scene uploaded before), best of three.
pub fn bench(
    mesh: penumbra::geometry::TriangleMesh,
    name: &str,
    sets: &[(&str, &Vec<penumbra::math::Ray>)],
) -> Result<(), Failure> {
    use penumbra::math::Transform;
    use penumbra_gpu::layout::GpuRay;
    let triangles = mesh.len();
    let bounds = mesh.bounds();
    let mut builder = penumbra::scene::SceneBuilder::new();
    // The queries use no camera; a scene must have one (and a size) all the same.
    builder.size(1, 1);
    let up = penumbra::math::Vec3::Y;
    builder.camera(bounds.max + up, bounds.min, up, 45.0);
    let material = builder.material(penumbra::material::Material::default());
    let m = builder.mesh(mesh, Vec::new(), name);
    builder
        .instance(m, &Transform::IDENTITY, material)
        .map_err(Failure::input)?;
    let scene = builder.build().map_err(Failure::input)?;
    let gpu = Gpu::open(AdapterPolicy::AnyPreferHardware).map_err(Failure::render)?;
    let t = std::time::Instant::now();
    let data = SceneData::from_scene(&scene).map_err(Failure::input)?;
    let flatten_s = t.elapsed().as_secs_f64();
    let device = penumbra_gpu::upload::DeviceScene::new(&gpu, data).map_err(Failure::render)?;
    let tracer = penumbra_gpu::trace::Tracer::new(&gpu, &device).map_err(Failure::render)?;
    println!(
        "{name}: {triangles} triangles on {} (BVH built and flattened in {flatten_s:.3} s); \
         nearest hits, Mrays/s (best of 3, transfers included)",
        gpu.adapter
    );
    for (set, rays) in sets {
        let gpu_rays: Vec<GpuRay> = rays.iter().map(GpuRay::from).collect();
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = std::time::Instant::now();
            tracer.trace(&gpu_rays).map_err(Failure::render)?;
            best = best.min(t.elapsed().as_secs_f64());
        }
        println!(
            "{set:<11} {:>9} rays  {:>8.2} Mrays/s",
            rays.len(),
            rays.len() as f64 * 1e-6 / best.max(1e-12)
        );
    }
    Ok(())
}
