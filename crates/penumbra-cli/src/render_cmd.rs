use crate::{print_warnings, Failure};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use penumbra::aov::files::AovFiles;
use penumbra::aov::{AovImage, AovSet};
use penumbra::denoise::{DenoiseOptions, Denoiser};
use penumbra::film::Image;
use penumbra::format::scene_file;
use penumbra::format::test_scene::ParseOptions;
use penumbra::geometry::{reset_stream_counts, stream_counts, StreamCounts};
use penumbra::render::{Adaptive, Checkpoint, Progressive, ProgressiveOptions, Stop};
use penumbra::scene::LightSelection;
use penumbra::{RenderOptions, RenderStats, Scene};
use penumbra_gpu::GpuError;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Arguments of `penumbra render`.
#[derive(Args)]
pub struct RenderArgs {
    /// The scene file: a .test scene, a glTF 2.0 file (.gltf or .glb), a pbrt-v4 scene
    /// (.pbrt), or a bare .obj or .ply mesh (framed by a default camera, lit by a white sky where it has no emitter).
    scene: PathBuf,
    /// Output image: .png (8-bit, gamma-encoded) or .exr (linear 32-bit float); defaults to the
    /// scene's `output` name, in the current directory.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Samples per pixel, overriding the scene's `spp`.
    #[arg(long)]
    spp: Option<u32>,
    /// Seed of the sample pattern.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Treat unknown commands as errors.
    #[arg(long)]
    strict: bool,
    /// No progress bar or closing line.
    #[arg(short, long)]
    quiet: bool,
    /// Acceleration structure (overrides the scene's `accel`): bvh, bvh-hq, kdtree, bsp,
    /// bsp-random, grid, octree, none.
    #[arg(long)]
    accel: Option<String>,
    /// Shadow cache (test each light's last occluder first): on or off.
    #[arg(long, value_parser = ["on", "off"])]
    shadow_cache: Option<String>,
    /// Adaptive depth control: stop mirror recursion below this ray weight (0: off).
    #[arg(long)]
    adaptive_depth: Option<f32>,
    /// Build mesh structures on first use (on) or all before rendering (off).
    #[arg(long, value_parser = ["on", "off"])]
    lazy_build: Option<String>,
    /// How the path tracer chooses the light it samples (overrides the scene's
    /// `lightselection`): power (in proportion to power) or bvh (a light BVH, per point).
    #[arg(long, value_parser = ["power", "bvh"])]
    light_selection: Option<String>,
    #[command(flatten)]
    checkpoints: crate::checkpoints::CheckpointArgs,
    /// Render passes until S seconds have passed (at least one pass), then write the image.
    /// With --noise-target, the last passes sample the pixels of the largest estimated
    /// errors that the time left can serve. On the GPU: whole samples (at least two), the
    /// adaptive ones too.
    #[arg(long, value_name = "S")]
    time_limit: Option<f64>,
    /// Adaptive sampling: each pixel stops once the estimated relative error (RMS) of its
    /// 3x3 neighbourhood is below E, between 0 and 1 (0.05 is 5 %). See docs/adaptive.md.
    #[arg(long, value_name = "E")]
    noise_target: Option<f64>,
    /// With --noise-target: samples every pixel takes before it may stop (default 32, or
    /// the maximum if fewer).
    #[arg(long, value_name = "N", requires = "noise_target")]
    min_spp: Option<u32>,
    /// With --noise-target: the most samples a pixel takes (default: --spp or the scene's).
    #[arg(
        long,
        value_name = "N",
        requires = "noise_target",
        conflicts_with = "spp"
    )]
    max_spp: Option<u32>,
    /// Memory the image buffers may take (bytes, or with a K, M, G or T suffix; `none`: no
    /// limit). Larger images are refused before rendering.
    #[arg(long, value_name = "SIZE", default_value = crate::limits::DEFAULT_MAX_MEMORY,
          value_parser = crate::limits::parse_size)]
    max_memory: u64,
    /// Arbitrary output variables to write beside the beauty, separated by commas: albedo,
    /// normal, depth, position, object, material, primitive, samples, variance. An .exr
    /// output holds them as layers (albedo.R/G/B, normal.X/Y/Z, depth.Z, position.X/Y/Z,
    /// object.id, material.id, primitive.id (UINT), samples.N (UINT), variance.R/G/B); a
    /// .png output gets OUT.NAME.png beside it. See docs/aovs.md.
    #[arg(long, value_name = "LIST", value_parser = parse_aovs)]
    aov: Option<AovSet>,
    /// Denoise the beauty with Open Image Denoise 2 (albedo and normal AOVs, which this adds
    /// to --aov, prefiltered for final-frame quality); an EXR keeps the noisy beauty as
    /// raw.R/G/B. The library is loaded before the render: see `penumbra denoise`.
    #[arg(long)]
    denoise: bool,
    #[command(flatten)]
    overrides: crate::overrides::OverrideArgs,
    /// Where to render: cpu, gpu (the GPU path tracer, docs/gpu.md: a hardware adapter, else
    /// a CPU Vulkan adapter; what it lacks is an error) or auto (a hardware GPU where the
    /// scene allows it, else the CPU). PENUMBRA_ADAPTER picks an adapter by name.
    #[arg(long, value_enum, default_value_t = crate::device::Device::Cpu)]
    device: crate::device::Device,
    /// After the closing line, what the ray streams did (rays, slab tests, group entries,
    /// packets: counts that do not depend on the machine's load, for comparing changes) and
    /// each thread's idle time in the frame's last 5 %.
    #[arg(long)]
    stats: bool,
}

/// `--aov`'s list, refused with the known names before anything is loaded.
fn parse_aovs(text: &str) -> Result<AovSet, String> {
    AovSet::parse(text)
}

/// `penumbra render`: load, check the output path, render, write atomically.
pub fn run(args: RenderArgs) -> Result<(), Failure> {
    let load_start = Instant::now();
    reset_stream_counts();
    let accel = args
        .accel
        .as_deref()
        .map(crate::trace::parse_accel)
        .transpose()?;
    if args
        .adaptive_depth
        .is_some_and(|w| !(0.0..1.0).contains(&w))
    {
        return Err(Failure::input("--adaptive-depth must be in [0, 1)"));
    }
    // The settings' own ranges, before the scene is loaded (its spp bounds --min-spp later).
    if let Some(e) = args.noise_target {
        if args.max_spp == Some(0) {
            return Err(Failure::input("--max-spp must be at least 1"));
        }
        let max = args.max_spp.unwrap_or(u32::MAX);
        Adaptive::new(e, args.min_spp, max)
            .map_err(|e| Failure::input(adaptive_message(e, "--max-spp")))?;
    }
    let overrides = args.overrides.overrides();
    let loaded = scene_file::load(
        &args.scene,
        ParseOptions {
            strict: args.strict,
        },
        &overrides,
        |s| {
            if let Some(k) = accel {
                s.accel = k;
            }
            if let Some(v) = &args.shadow_cache {
                s.shadow_cache = v == "on";
            }
            if let Some(w) = args.adaptive_depth {
                s.min_weight = w;
            }
            if let Some(v) = &args.lazy_build {
                s.lazy_build = v == "on";
            }
            if args.noise_target.is_some() {
                // Adaptive sampling needs sample prefixes that cover the pixel (docs/adaptive.md).
                s.sampler = penumbra::sampling::SamplerKind::Sobol;
            }
            if let Some(k) = args
                .light_selection
                .as_deref()
                .and_then(LightSelection::parse)
            {
                s.light_selection = k;
            }
        },
    )?;
    print_warnings(&loaded.warnings);
    let scene_name = args.scene.display().to_string();
    // A size from the command line is not the file's line.
    let size_at = loaded
        .size_line
        .filter(|_| overrides.size.is_none())
        .map(|line| (scene_name.as_str(), line));
    let scene = loaded.scene;
    let load_seconds = load_start.elapsed().as_secs_f64();

    let out_path = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(&scene.settings.output));
    let format = crate::output::checked_format(&out_path, &args.scene, "scene")?;
    if args.spp == Some(0) {
        return Err(Failure::input("--spp must be at least 1"));
    }
    let spp = args.max_spp.or(args.spp);
    let adaptive = match args.noise_target {
        Some(e) => {
            let max = spp.unwrap_or(scene.settings.spp).max(1);
            let max_from = match (args.max_spp, args.spp) {
                (Some(_), _) => "--max-spp",
                (None, Some(_)) => "--spp",
                (None, None) => "the scene's spp",
            };
            let a = Adaptive::new(e, args.min_spp, max)
                .map_err(|e| Failure::input(adaptive_message(e, max_from)))?;
            Some(a)
        }
        None => None,
    };
    if args.threads == Some(0) {
        return Err(Failure::input("--threads must be at least 1"));
    }
    // Refuse an image whose buffers cannot fit before allocating them.
    let checkpointing = args.checkpoints.checkpoint.is_some() || args.checkpoints.resume.is_some();
    let st = &scene.settings;
    // Decoded textures are held for the whole render: they count against the limit too.
    let textures = scene.texture_bytes() as u64;
    if textures > args.max_memory {
        return Err(Failure::input(format!(
            "the scene's textures take {} decoded (MIP levels included), more than --max-memory {}",
            crate::limits::human(textures),
            crate::limits::human(args.max_memory)
        )));
    }
    let max_memory = args.max_memory - textures;
    let mut aovs = args.aov.unwrap_or_default();
    // Loaded before the render, so that a missing library fails first.
    let denoiser = match args.denoise {
        true => {
            aovs = penumbra::denoise::render::with_denoiser_features(aovs);
            Some(Denoiser::load().map_err(Failure::input)?)
        }
        false => None,
    };
    crate::limits::check_image(
        st.width,
        st.height,
        checkpointing,
        aovs,
        adaptive.is_some(),
        max_memory,
        size_at,
    )?;
    // Reserve the outputs now: an unwritable path fails before the render, not after it.
    let output = AovFiles::reserve(&out_path, format, aovs)?;

    let options = RenderOptions {
        threads: args.threads,
        spp,
        seed: args.seed,
        max_memory,
        aovs,
        adaptive,
        ..Default::default()
    };
    let device = args.checkpoints.device(args.device)?;
    if let Some(job) = crate::device::prepare(device, &scene, &cpu_only_flags(&args))? {
        let run = crate::device::GpuRun {
            time_limit: time_limit(&args)?,
            every: args.checkpoints.check(&args.scene, &out_path)?,
            flags: &args.checkpoints,
            out_path: &out_path,
            quiet: args.quiet,
        };
        match crate::device::render(job, &scene, &options, &run) {
            Ok((mut image, ended, line)) => {
                let raw = denoise(&denoiser, &mut image)?;
                // The image so far, complete or not, as the CPU's renders write it.
                output.write(&image, raw.as_ref(), scene.settings.gamma)?;
                ended.finish(options.spp(&scene), &out_path, args.quiet)?;
                if !args.quiet {
                    eprintln!("{line} -> {}", out_path.display());
                }
                return Ok(());
            }
            Err(GpuError::Checkpoint(e)) => return Err(e.into()),
            Err(e) if device == crate::device::Device::Auto => {
                eprintln!("penumbra: --device auto: {e}; rendering on the CPU");
            }
            Err(e) => return Err(Failure::render(e)),
        }
    }
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        // Drawn only when stderr is a terminal.
        ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta}{msg}",
        )
        .expect("a valid template"),
    );
    let pixels = st.width as f64 * st.height as f64;
    // Set by the render once it knows it (adaptive sampling: pixels that have stopped).
    let converged = std::sync::OnceLock::<Arc<std::sync::atomic::AtomicUsize>>::new();
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        if let Some(c) = converged.get().filter(|_| adaptive.is_some()) {
            let fraction = c.load(Ordering::Relaxed) as f64 / pixels;
            bar.set_message(penumbra::render::adaptive::progress_note(fraction));
        }
    };
    let (mut image, stats, stop) =
        render_progressive(&scene, &options, &args, &out_path, &converged, &progress)?;
    bar.finish_and_clear();
    let raw = denoise(&denoiser, &mut image)?;
    // The image so far, complete or not (a time limit or an interrupt), in the chosen format.
    output.write(&image, raw.as_ref(), scene.settings.gamma)?;
    let spp = options.spp(&scene);
    let done = stop.spp_done;
    let converged_note = match stop.converged {
        Some(fraction) => format!(
            " ({:.1} % of pixels converged, {:.1} spp on average)",
            100.0 * fraction,
            stats.samples as f64 / pixels
        ),
        None => String::new(),
    };
    stop.finish(spp, &out_path, args.quiet)?;
    if !args.quiet {
        let st = &scene.settings;
        let per_second = |n: u64| n as f64 * 1e-6 / stats.seconds.max(1e-9);
        eprintln!(
            "rendered {}x{} in {:.3} s (load {:.3} s): {:.2} M rays, {:.2} Mrays/s, {:.2} Msamples/s, {} spp{} -> {}",
            st.width,
            st.height,
            stats.seconds,
            load_seconds,
            stats.rays as f64 * 1e-6,
            per_second(stats.rays),
            per_second(stats.samples),
            done,
            converged_note,
            out_path.display()
        );
    }
    if args.stats {
        print_stream_counts();
        print_tail_idle(&stats);
    }
    Ok(())
}

/// With `denoiser`, replaces `image`'s beauty by its denoised form and returns the raw one.
fn denoise(denoiser: &Option<Denoiser>, image: &mut AovImage) -> Result<Option<Image>, Failure> {
    let Some(d) = denoiser else {
        return Ok(None);
    };
    let denoised = d.denoise_render(image, &DenoiseOptions::default())?;
    Ok(Some(std::mem::replace(&mut image.beauty, denoised)))
}

/// The flags given that only the CPU renderer has.
fn cpu_only_flags(args: &RenderArgs) -> Vec<&'static str> {
    [(args.stats, "--stats"), (args.accel.is_some(), "--accel")]
        .into_iter()
        .filter_map(|(given, flag)| given.then_some(flag))
        .collect()
}

/// Each worker thread's idle time in the frame's last 5 %: how well the tiles kept every core
/// busy to the end.
fn print_tail_idle(stats: &RenderStats) {
    let window = stats.seconds * penumbra::render::TAIL_FRACTION;
    let threads: Vec<String> = stats
        .tail_idle
        .iter()
        .enumerate()
        .map(|(i, idle)| {
            format!(
                "{i}: {:.1} ms ({:.0} %)",
                idle * 1e3,
                100.0 * idle / window.max(1e-12)
            )
        })
        .collect();
    eprintln!(
        "threads idle in the frame's last {:.0} % ({:.1} ms): {}",
        penumbra::render::TAIL_FRACTION * 100.0,
        window * 1e3,
        threads.join(", ")
    );
}

/// The streams' counts of this process (one render), for nearest hits and shadow rays.
fn print_stream_counts() {
    let per_ray = |n: u64, c: &StreamCounts| n as f64 / (c.rays - c.left).max(1) as f64;
    for (name, c) in ["nearest hits", "shadow rays"].iter().zip(stream_counts()) {
        eprintln!(
            "ray streams, {name}: {} rays ({} left to the tree), {} slab tests ({:.2} a ray), \
             {} group entries ({:.2} a ray), {} packets ({:.2} rays a packet)",
            c.rays,
            c.left,
            c.slab_tests,
            per_ray(c.slab_tests, &c),
            c.entries,
            per_ray(c.entries, &c),
            c.packets,
            c.rays_per_packet()
        );
    }
}

/// An adaptive setting's refusal in the flags' names, the maximum's named by `max_from`.
fn adaptive_message(e: String, max_from: &str) -> String {
    let e = e
        .replace("the noise target", "--noise-target")
        .replace("the minimum samples per pixel", "--min-spp");
    match e.strip_suffix(')') {
        Some(head) if head.contains("more than the maximum") => format!("{head}, {max_from})"),
        _ => e,
    }
}

/// `--time-limit`, checked.
fn time_limit(args: &RenderArgs) -> Result<Option<Duration>, Failure> {
    match args.time_limit {
        Some(t) if !(t >= 0.0 && t.is_finite()) => Err(Failure::input(
            "--time-limit must be a number of seconds, at least 0",
        )),
        t => Ok(t.map(Duration::from_secs_f64)),
    }
}

/// Renders pass by pass with the checkpoint, resume, time-limit and interrupt flags: SIGINT
/// (Ctrl-C) stops at the next tile, keeping the passes done; a second one exits at once.
fn render_progressive(
    scene: &Scene,
    options: &RenderOptions,
    args: &RenderArgs,
    out_path: &Path,
    converged: &std::sync::OnceLock<Arc<std::sync::atomic::AtomicUsize>>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(AovImage, RenderStats, crate::checkpoints::Ended), Failure> {
    let every = args.checkpoints.check(&args.scene, out_path)?;
    let time_limit = time_limit(args)?;
    let mut render = match &args.checkpoints.resume {
        Some(path) => {
            let c = Checkpoint::read(path)?;
            Progressive::resume(scene, options, c, &path.display().to_string())?
        }
        None => Progressive::new(scene, options)?,
    };
    let interrupted = crate::interrupt_flag("a checkpoint and the image so far");
    let limits = ProgressiveOptions {
        time_limit,
        checkpoint: args.checkpoints.checkpoint.clone(),
        checkpoint_every: every,
    };
    let _ = converged.set(render.converged_pixels());
    let how = render.run(&limits, progress, Some(&interrupted))?;
    let checkpoint = args.checkpoints.save_path(how, out_path);
    if how != Stop::Complete {
        if let Some(path) = &checkpoint {
            render.checkpoint().write(path)?;
        }
    }
    let stats = render.stats();
    Ok((
        render.aov_image(),
        stats,
        crate::checkpoints::Ended {
            how,
            checkpoint,
            spp_done: render.samples_done(),
            converged: render
                .accumulator()
                .adaptive
                .as_ref()
                .map(|a| a.converged_fraction()),
        },
    ))
}
