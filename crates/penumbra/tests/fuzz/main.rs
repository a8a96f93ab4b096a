//! Fuzzing of every parser on stable Rust: seeded random mutations (byte flips, truncations,
//! token swaps, line duplication, numbers turned huge, NaN or negative, line endings, BOM,
//! invalid UTF-8) of real inputs (the course scenes, small slices of the meshes in
//! `../shared/models`, and built-in seeds that exercise every command), fed to the `.test`,
//! OBJ, MTL and PLY (ascii and both binary encodings), glTF (JSON and GLB) and pbrt-v4
//! readers.
//!
//! Every input must give `Ok` or `Err`, never a panic; a successful result must keep the
//! readers' invariants (`MeshData::validate`), build, and (for scenes) render a tiny image; no
//! input may take long; the parse may not allocate more than [`ALLOC_PER_BYTE`] bytes per input
//! byte (plus a small constant), measured by a counting allocator.
//!
//! The normal suite runs a few thousand inputs per format (about a second). The long target:
//!
//! ```sh
//! PENUMBRA_FUZZ_ITERS=200000 PENUMBRA_FUZZ_SEED=7 \
//!     cargo test --release -p penumbra --test fuzz -- --ignored --nocapture
//! ```
//!
//! A failing input is written to `target/tmp/fuzz-failures/` and its seed and iteration are
//! printed, so `PENUMBRA_FUZZ_SEED` reproduces it.

#[path = "../common/mod.rs"]
mod common;
mod corpus;
mod gltf_corpus;
mod mutator;
mod pbrt_corpus;
mod targets;
mod words;

use common::peak_during;
use corpus::*;
use mutator::*;
use penumbra::format::mesh::MeshData;
use penumbra::format::test_scene::{self, ParseOptions};
use penumbra::format::{obj, ply};
use penumbra::geometry::{MeshAccel, TriangleMesh};
use penumbra::math::{Ray, Vec3};
use penumbra::sampling::Pcg32;
use penumbra::RenderOptions;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};
use targets::*;
use words::*;

/// Bytes a parse may hold per byte of input: the largest growth is a face corner (two bytes,
/// `1 `) becoming a 12-byte triangle plus normal and material indices, in a vector that may
/// be moved while it grows.
const ALLOC_PER_BYTE: usize = 64;
/// Plus this much whatever the input (parser state, small tables, mesh files a scene names).
const ALLOC_SLACK: usize = 4 << 20;
/// No input of the fuzz suite (a few KiB) may take longer than this to parse, build and render.
const SLOW: Duration = Duration::from_secs(5);

// ---------------------------------------------------------------------------------------------
// Watchdog: an input that hangs aborts the process after saying which one it was.

struct Current {
    started: Instant,
    what: String,
    input: Vec<u8>,
}

fn watchdog() -> &'static Mutex<Vec<Option<Current>>> {
    static W: OnceLock<Mutex<Vec<Option<Current>>>> = OnceLock::new();
    W.get_or_init(|| {
        std::thread::spawn(|| loop {
            std::thread::sleep(Duration::from_millis(200));
            let w = watchdog().lock().unwrap_or_else(|e| e.into_inner());
            for c in w.iter().flatten() {
                if c.started.elapsed() > Duration::from_secs(60) {
                    let path = save(&c.what, &c.input);
                    eprintln!("fuzz: input hangs (over 60 s): {}, saved to {path}", c.what);
                    std::process::abort();
                }
            }
        });
        Mutex::new(Vec::new())
    })
}

/// Registers the running input of slot `slot`.
fn watch(slot: usize, what: Option<(String, &[u8])>) {
    let mut w = watchdog().lock().unwrap_or_else(|e| e.into_inner());
    if w.len() <= slot {
        w.resize_with(slot + 1, || None);
    }
    w[slot] = what.map(|(what, input)| Current {
        started: Instant::now(),
        what,
        input: input.to_vec(),
    });
}

/// Writes a failing input to `target/tmp/fuzz-failures/`, returning the path.
fn save(what: &str, input: &[u8]) -> String {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(format!("{}.bin", what.replace(' ', "-")));
    let _ = std::fs::write(&path, input);
    path.display().to_string()
}

// ---------------------------------------------------------------------------------------------
// The driver.

static SLOT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Runs `iterations` mutated inputs of `target` from `seed`; panics with a summary naming the
/// first failing input.
fn fuzz(target: Target, seed: u64, iterations: usize) {
    let seeds = target.seeds();
    assert!(!seeds.is_empty());
    let slot = SLOT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut m = Mutator::new(seed, target as u64);
    let start = Instant::now();
    let (mut accepted, mut refused, mut slowest) = (0, 0, Duration::ZERO);
    // Seeds unchanged first, then mutants (a few of them mutated again from a mutant).
    let mut last: Vec<u8> = Vec::new();
    for i in 0..iterations + seeds.len() {
        let mut input = if i < seeds.len() {
            seeds[i].clone()
        } else if m.chance(20) && !last.is_empty() {
            last.clone()
        } else {
            m.pick(seeds).clone()
        };
        if i >= seeds.len() {
            m.mutate(&mut input, target.words(), seeds);
        }
        watch(
            slot,
            Some((format!("{target:?} seed {seed} iteration {i}"), &input)),
        );
        let t = Instant::now();
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| target.run(&input)));
        let took = t.elapsed();
        watch(slot, None);
        let failure = match result {
            Ok(Ok(ok)) => {
                *if ok { &mut accepted } else { &mut refused } += 1;
                (took > SLOW).then(|| format!("took {took:?}"))
            }
            Ok(Err(e)) => Some(e),
            Err(p) => Some(format!(
                "panicked: {}",
                p.downcast_ref::<String>()
                    .map(String::as_str)
                    .or(p.downcast_ref::<&str>().copied())
                    .unwrap_or("?")
            )),
        };
        if let Some(f) = failure {
            let path = save(&format!("{target:?} seed {seed} iteration {i}"), &input);
            let shown: String = input
                .escape_ascii()
                .to_string()
                .chars()
                .take(3000)
                .collect();
            panic!("{target:?}: seed {seed}, iteration {i}: {f}\ninput saved to {path}\n{shown}");
        }
        slowest = slowest.max(took);
        last = input;
    }
    println!(
        "{target:?}: {} inputs ({accepted} accepted, {refused} refused with an error) in {:?}, \
         slowest {slowest:?}",
        accepted + refused,
        start.elapsed()
    );
}

fn iterations(default: usize) -> usize {
    std::env::var("PENUMBRA_FUZZ_ITERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn seed() -> u64 {
    std::env::var("PENUMBRA_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
}

#[test]
fn fuzz_test_scene() {
    fuzz(Target::Scene, 1, 4000);
}

#[test]
fn fuzz_obj() {
    fuzz(Target::Obj, 1, 4000);
}

#[test]
fn fuzz_mtl() {
    fuzz(Target::Mtl, 1, 3000);
}

#[test]
fn fuzz_ply() {
    fuzz(Target::Ply, 1, 8000);
}

#[test]
fn fuzz_gltf() {
    fuzz(Target::Gltf, 1, 3000);
}

#[test]
fn fuzz_pbrt() {
    fuzz(Target::Pbrt, 1, 3000);
}

/// The long run, by hand: `PENUMBRA_FUZZ_ITERS` inputs per format (default 100,000) from
/// `PENUMBRA_FUZZ_SEED` (default 1).
#[test]
#[ignore]
fn fuzz_long() {
    let (n, s) = (iterations(100_000), seed());
    println!("fuzz_long: {n} inputs per format, seed {s}");
    std::thread::scope(|scope| {
        for t in [
            Target::Scene,
            Target::Obj,
            Target::Mtl,
            Target::Ply,
            Target::Gltf,
            Target::Pbrt,
        ] {
            scope.spawn(move || fuzz(t, s, n));
        }
    });
}
