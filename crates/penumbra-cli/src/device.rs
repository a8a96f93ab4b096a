//! `--device gpu|cpu|auto` of `render` and `info --adapters`: where a render runs, and the
//! GPU render (crates/penumbra-gpu) with its fallback to the CPU under `auto`.

use crate::Failure;
use clap::ValueEnum;
use penumbra::aov::AovImage;
use penumbra::{RenderOptions, Scene};
use penumbra_gpu::scene::SceneData;
use penumbra_gpu::{AdapterPolicy, Gpu, GpuError, GpuJob, Placement, StopWhen};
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

/// How a GPU render ended: its closing line, the samples per pixel it took, and whether
/// Ctrl-C stopped it.
pub struct GpuEnded {
    pub line: String,
    pub spp: u32,
    pub interrupted: bool,
}

/// Renders `job` and returns the image with its AOVs and how it ended: after `time_limit`, or
/// at Ctrl-C (a second one exits at once), with the whole samples taken by then.
pub fn render(
    job: GpuJob,
    scene: &Scene,
    options: &RenderOptions,
    quiet: bool,
    time_limit: Option<Duration>,
) -> Result<(AovImage, GpuEnded), penumbra_gpu::GpuError> {
    let progress = |done: u32, total: u32| {
        if !quiet {
            eprint!("\rGPU: {done} of {total} spp");
        }
    };
    let interrupted = crate::interrupt_flag("the image so far");
    let stop = StopWhen {
        time_limit,
        interrupt: Some(&interrupted),
    };
    let (image, stats) = job.render(scene, options, &progress, stop)?;
    if !quiet {
        eprintln!();
    }
    let line = format!(
        "rendered {}x{} on {} in {:.3} s: {:.2} Msamples/s",
        image.beauty.width,
        image.beauty.height,
        stats.adapter,
        stats.seconds,
        stats.samples as f64 * 1e-6 / stats.seconds.max(1e-9)
    );
    let ended = GpuEnded {
        line,
        spp: stats.spp,
        interrupted: interrupted.load(Ordering::SeqCst),
    };
    Ok((image, ended))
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
