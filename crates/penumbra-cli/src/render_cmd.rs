use crate::{print_warnings, Failure};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use penumbra::film::OutputFile;
use penumbra::format::test_scene::{self, ParseOptions};
use penumbra::RenderOptions;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `penumbra render`.
#[derive(Args)]
pub struct RenderArgs {
    /// The scene file (.test).
    scene: PathBuf,
    /// Output image (.png); defaults to the scene's `output` name, in the current directory.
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
}

fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// `penumbra render`: load, check the output path, render, write atomically.
pub fn run(args: RenderArgs) -> Result<(), Failure> {
    let load_start = Instant::now();
    let loaded = test_scene::load(
        &args.scene,
        ParseOptions {
            strict: args.strict,
        },
    )?;
    print_warnings(&loaded.warnings);
    let scene = loaded.scene;
    let load_seconds = load_start.elapsed().as_secs_f64();

    let out_path = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(&scene.settings.output));
    let ext = out_path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("png") {
        return Err(Failure::input(format!(
            "{}: unsupported output format (use a .png file name)",
            out_path.display()
        )));
    }
    if same_file(&out_path, &args.scene) {
        return Err(Failure::input(format!(
            "{}: refusing to write the image over the input scene",
            out_path.display()
        )));
    }
    if args.spp == Some(0) {
        return Err(Failure::input("--spp must be at least 1"));
    }
    if args.threads == Some(0) {
        return Err(Failure::input("--threads must be at least 1"));
    }
    // Reserve the output now: an unwritable path fails before the render, not after it.
    let output = OutputFile::create(&out_path)?;

    let options = RenderOptions {
        threads: args.threads,
        spp: args.spp,
        seed: args.seed,
        ..Default::default()
    };
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        // Drawn only when stderr is a terminal.
        ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta}",
        )
        .expect("a valid template"),
    );
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let (image, stats) = penumbra::render(&scene, &options, &progress, None)?;
    bar.finish_and_clear();
    output.write_png(&image, scene.settings.gamma)?;
    if !args.quiet {
        let st = &scene.settings;
        eprintln!(
            "rendered {}x{} in {:.3} s (load {:.3} s): {:.2} M rays, {:.2} Mrays/s, {} spp -> {}",
            st.width,
            st.height,
            stats.seconds,
            load_seconds,
            stats.rays as f64 * 1e-6,
            stats.rays as f64 * 1e-6 / stats.seconds.max(1e-9),
            options.spp.unwrap_or(st.spp),
            out_path.display()
        );
    }
    Ok(())
}
