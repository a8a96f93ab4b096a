//! `penumbra view SCENE`: serves the interactive viewer (`penumbra-view`) and prints its URL
//! until Ctrl-C.

use crate::Failure;
use clap::Args;
use penumbra::format::scene_file;
use penumbra::format::test_scene::ParseOptions;
use penumbra::render::RenderOptions;
use penumbra_view::watch::Reload;
use penumbra_view::{ViewDevice, Viewer, ViewerOptions};
use std::net::IpAddr;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// `penumbra view`'s arguments.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// The scene file (.test, .gltf, .glb, .pbrt, or a bare .obj or .ply).
    scene: PathBuf,
    /// Port to serve on (0: any free port).
    #[arg(long, default_value_t = 0)]
    port: u16,
    /// Address to bind. Anything but a loopback address lets other machines reach the
    /// viewer (they still need the token in the URL).
    #[arg(long, default_value = "127.0.0.1")]
    host: IpAddr,
    /// Open the page in the system's browser.
    #[arg(long)]
    open: bool,
    /// Where the save button writes (.png or .exr); default beside the scene,
    /// NAME-view-<spp>spp.png or .exr.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Samples per pixel, replacing the scene's `spp`.
    #[arg(long)]
    spp: Option<u32>,
    /// Seed of the sample pattern.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Render threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Restart every camera change at full size and 16 samples, without the small previews
    /// (the naive viewer that bench/viewer_latency.py compares with).
    #[arg(long)]
    no_preview: bool,
    /// Treat unknown commands as errors.
    #[arg(long)]
    strict: bool,
    /// Where to render: cpu, gpu (the GPU backend, docs/gpu.md: the scene uploaded once and
    /// kept across camera moves; what it lacks is an error) or auto (a hardware GPU where
    /// the scene allows it, else the CPU). PENUMBRA_ADAPTER picks an adapter by name.
    #[arg(long, value_enum, default_value_t = crate::device::Device::Cpu)]
    device: crate::device::Device,
    #[command(flatten)]
    overrides: crate::overrides::OverrideArgs,
}

/// Loads the scene, serves it until Ctrl-C, then stops cleanly.
pub fn run(args: ViewArgs) -> Result<(), Failure> {
    if args.spp == Some(0) || args.threads == Some(0) {
        return Err(Failure::input("--spp and --threads must be at least 1"));
    }
    if let Some(out) = &args.output {
        crate::output::checked_format(out, &args.scene, "scene")?;
    }
    let (path, strict, overrides) = (args.scene.clone(), args.strict, args.overrides.overrides());
    let load = move || scene_file::load(&path, ParseOptions { strict }, &overrides, |_| {});
    let loaded = load()?;
    crate::print_warnings(&loaded.warnings);
    // The scene is checked, and the device opened, before anything is served.
    let device = match crate::device::prepare(args.device, &loaded.scene, &[])? {
        Some(job) => {
            eprintln!("penumbra view: rendering on {}", job.adapter());
            ViewDevice::Gpu(job.device().clone())
        }
        None => ViewDevice::Cpu,
    };
    let options = ViewerOptions {
        host: args.host,
        port: args.port,
        scene_path: Some(args.scene.clone()),
        output: args.output.clone(),
        render: RenderOptions {
            threads: args.threads,
            spp: args.spp,
            seed: args.seed,
            ..Default::default()
        },
        previews: !args.no_preview,
        unwatched: None,
        embeddable: false,
        device,
    };
    // Every file the scene reads is watched: saving one reloads the scene.
    let reload = Reload {
        files: loaded.files.clone(),
        load: Box::new(move || {
            load()
                .map(|l| (l.scene, l.files))
                .map_err(|e| e.to_string())
        }),
    };
    let viewer = Viewer::start_watching(loaded.scene, options, Some(reload))
        .map_err(|e| Failure::input(format!("cannot serve on {}:{}: {e}", args.host, args.port)))?;
    let url = viewer.url();
    println!("penumbra view: {url}");
    if !args.host.is_loopback() {
        eprintln!(
            "penumbra: warning: serving on {} (reachable from other machines with the token)",
            viewer.addr()
        );
    }
    if args.open {
        open_browser(&url);
    }
    let interrupted = Arc::new(AtomicBool::new(false));
    let flag = interrupted.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .map_err(|e| Failure::render(format!("cannot handle Ctrl-C: {e}")))?;
    while !interrupted.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(50));
    }
    eprintln!("penumbra view: stopping");
    viewer.stop();
    Ok(())
}

/// Starts the system's browser on `url` (a failure is only reported: the URL is printed).
fn open_browser(url: &str) {
    let program = match std::env::consts::OS {
        "macos" => "open",
        "windows" => "explorer",
        _ => "xdg-open",
    };
    if let Err(e) = std::process::Command::new(program).arg(url).spawn() {
        eprintln!("penumbra: warning: cannot start a browser ({program}: {e}); open the URL above");
    }
}
