//! `penumbra`: the command line over the library. `render` renders a `.test` scene to PNG or
//! EXR (with checkpoints, resume and time limits), `info` prints what a scene holds, `trace`
//! answers a file of rays against a mesh, `bench` measures the accelerators and `denoise`
//! denoises an EXR file with Open Image Denoise 2, `view` serves an interactive render to
//! the browser. Library errors
//! become the exit codes of [`exit`], documented in the README; progress and warnings go to the
//! terminal.

mod bench;
mod checkpoints;
mod denoise_cmd;
mod device;
mod info;
mod limits;
mod output;
mod overrides;
mod render_cmd;
mod trace;
mod view_cmd;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit codes, documented in the README.
pub mod exit {
    /// The scene or its arguments are bad (parse error, missing file, unsupported feature).
    pub const BAD_INPUT: u8 = 1;
    /// The command line itself is malformed (clap's own code).
    pub const USAGE: u8 = 2;
    /// Rendering or writing the output failed.
    pub const RENDER_FAILED: u8 = 3;
    /// Interrupted by SIGINT (Ctrl-C), after saving a checkpoint and the image so far.
    pub const INTERRUPTED: u8 = 130;
}

#[derive(Parser)]
#[command(
    name = "penumbra",
    version,
    about = "A ray tracer for the CSE167/CSE168 .test scene format"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an image.
    Render(Box<render_cmd::RenderArgs>),
    /// Intersect rays from a file with a mesh, writing hit records.
    Trace(trace::TraceArgs),
    /// Measure build time, memory and ray throughput of the accelerators.
    Bench(bench::BenchArgs),
    /// Denoise an EXR file's beauty with Open Image Denoise 2 (albedo and normal layers used).
    Denoise(denoise_cmd::DenoiseArgs),
    /// Serve an interactive, progressive render of a scene to the browser.
    View(view_cmd::ViewArgs),
    /// Print what a scene holds: primitives, lights, bounds, settings; or the GPU adapters.
    Info {
        /// The scene file (.test, .gltf, .glb, .pbrt, or a bare .obj or .ply).
        #[arg(required_unless_present = "adapters")]
        scene: Option<PathBuf>,
        /// List the GPU adapters (name, backend, driver, limits) and which one `render
        /// --device gpu` and `--device auto` would take.
        #[arg(long)]
        adapters: bool,
        /// Treat unknown commands as errors.
        #[arg(long)]
        strict: bool,
        /// Threads that load and build the scene (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        #[command(flatten)]
        overrides: overrides::OverrideArgs,
    },
}

/// A failure with the exit code it maps to.
pub struct Failure {
    code: u8,
    message: String,
}

/// A flag that Ctrl-C (SIGINT) sets, saying `saving` on stderr; a second Ctrl-C exits at
/// once. Only one handler per process: a second render in the same process keeps the first.
pub fn interrupt_flag(saving: &'static str) -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let interrupted = std::sync::Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(exit::INTERRUPTED as i32);
        }
        eprintln!("\npenumbra: interrupted: saving {saving} (Ctrl-C again to quit now)");
    });
    interrupted
}

impl Failure {
    /// A bad-input failure.
    pub fn input(e: impl std::fmt::Display) -> Self {
        Failure {
            code: exit::BAD_INPUT,
            message: e.to_string(),
        }
    }

    /// A render stopped by SIGINT.
    pub fn interrupted(message: impl std::fmt::Display) -> Self {
        Failure {
            code: exit::INTERRUPTED,
            message: message.to_string(),
        }
    }

    /// A render or output failure.
    pub fn render(e: impl std::fmt::Display) -> Self {
        Failure {
            code: exit::RENDER_FAILED,
            message: e.to_string(),
        }
    }
}

/// Maps library errors to exit codes: what the user gave is bad, or the work failed.
impl From<penumbra::Error> for Failure {
    fn from(e: penumbra::Error) -> Self {
        match e {
            penumbra::Error::Write { .. }
            | penumbra::Error::Image { .. }
            | penumbra::Error::Denoise(_) => Failure::render(e),
            _ => Failure::input(e),
        }
    }
}

/// Prints warnings, at most a screenful, then a count of the rest.
pub fn print_warnings(warnings: &[penumbra::format::Warning]) {
    const SHOWN: usize = 20;
    for w in warnings.iter().take(SHOWN) {
        eprintln!("{w}");
    }
    if warnings.len() > SHOWN {
        eprintln!("... and {} more warnings", warnings.len() - SHOWN);
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { exit::USAGE } else { 0 });
        }
    };
    if let Err(value) = penumbra::simd::requested() {
        eprintln!(
            "penumbra: warning: PENUMBRA_SIMD={value:?} names no level (baseline, avx2, avx512): \
             ignored, running at {}",
            penumbra::simd::level()
        );
    }
    let result = match cli.command {
        Command::Render(args) => render_cmd::run(*args),
        Command::Info {
            scene,
            adapters,
            strict,
            threads,
            overrides,
        } => {
            if adapters {
                device::print_adapters();
            }
            match scene {
                Some(scene) => info::run(&scene, strict, threads, &overrides.overrides()),
                None => Ok(()),
            }
        }
        Command::Trace(args) => trace::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Denoise(args) => denoise_cmd::run(args),
        Command::View(args) => view_cmd::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("penumbra: error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
