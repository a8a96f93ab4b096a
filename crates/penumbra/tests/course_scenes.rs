//! The course's hw1 scenes: every one parses and renders, its image matches the regression
//! reference kept in `references/hw1.txt` (block means, checked by eye and against the closed
//! forms of `closed_form.rs` before being recorded), and the image does not depend on the
//! thread count or tile size.
//!
//! The scenes live in `../shared/scenes/course/hw1` beside the repository; without it the tests
//! record a skip (see `penumbra::test_support`) and pass vacuously, or fail where the shared
//! data is required. `PENUMBRA_BLESS=1` rewrites the references.

use penumbra::format::test_scene::{load, ParseOptions};
use penumbra::test_support::shared_path;
use penumbra::{render, Image, RenderOptions};
use std::fmt::Write;
use std::path::PathBuf;

const BLOCKS_X: u32 = 8;
const BLOCKS_Y: u32 = 6;
/// One 8-bit level on a block mean: a changed formula moves whole blocks by far more.
const TOLERANCE: f32 = 1.0 / 255.0;

fn course_dir() -> Option<PathBuf> {
    shared_path(env!("CARGO_MANIFEST_DIR"), "scenes/course/hw1")
}

fn scenes(dir: &PathBuf) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "test"))
        .collect();
    v.sort();
    v
}

/// Mean of the clamped, gamma-encoded 8-bit image over a grid of blocks.
fn block_means(img: &Image, gamma: f32) -> Vec<f32> {
    let rgb = img.to_rgb8(gamma);
    let mut out = Vec::new();
    for by in 0..BLOCKS_Y {
        for bx in 0..BLOCKS_X {
            let (x0, x1) = (bx * img.width / BLOCKS_X, (bx + 1) * img.width / BLOCKS_X);
            let (y0, y1) = (by * img.height / BLOCKS_Y, (by + 1) * img.height / BLOCKS_Y);
            let mut sum = [0u64; 3];
            for y in y0..y1 {
                for x in x0..x1 {
                    let i = 3 * (y * img.width + x) as usize;
                    for c in 0..3 {
                        sum[c] += rgb[i + c] as u64;
                    }
                }
            }
            let n = ((x1 - x0) * (y1 - y0)) as f32 * 255.0;
            out.extend(sum.iter().map(|&s| s as f32 / n));
        }
    }
    out
}

#[test]
fn hw1_scenes_render_and_match_references() {
    let Some(dir) = course_dir() else { return };
    let ref_path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/references/hw1.txt");
    let bless = std::env::var_os("PENUMBRA_BLESS").is_some();
    let stored = std::fs::read_to_string(&ref_path).unwrap_or_default();
    let mut written = String::new();
    let files = scenes(&dir);
    assert_eq!(files.len(), 10, "all ten hw1 scenes present");
    for path in files {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        let loaded = load(&path, ParseOptions { strict: true })
            .unwrap_or_else(|e| panic!("{name} must parse in strict mode: {e}"));
        let (img, stats) =
            render(&loaded.scene, &RenderOptions::default(), &|_, _| {}, None).unwrap();
        assert!(stats.rays >= (img.width * img.height) as u64);
        let means = block_means(&img, loaded.scene.settings.gamma);
        let _ = writeln!(
            written,
            "{name} {}",
            means
                .iter()
                .map(|m| format!("{m:.4}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        if bless {
            continue;
        }
        let line = stored
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name.as_str()))
            .unwrap_or_else(|| panic!("no reference for {name}: run with PENUMBRA_BLESS=1"));
        let want: Vec<f32> = line
            .split_whitespace()
            .skip(1)
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(want.len(), means.len());
        for (i, (g, w)) in means.iter().zip(&want).enumerate() {
            let (block, channel) = (i / 3, i % 3);
            assert!(
                (g - w).abs() <= TOLERANCE,
                "{name}: block ({}, {}) channel {channel}: {g:.4} vs reference {w:.4}",
                block as u32 % BLOCKS_X,
                block as u32 / BLOCKS_X
            );
        }
    }
    if bless {
        std::fs::write(&ref_path, written).unwrap();
    }
}

#[test]
fn image_is_identical_for_any_thread_count_and_tile_size() {
    let Some(dir) = course_dir() else { return };
    for name in ["scene5.test", "scene6.test"] {
        let scene = load(&dir.join(name), ParseOptions::default())
            .unwrap()
            .scene;
        let run = |threads, tile_size| {
            let opts = RenderOptions {
                threads: Some(threads),
                tile_size,
                ..Default::default()
            };
            render(&scene, &opts, &|_, _| {}, None).unwrap().0
        };
        let reference = run(1, 16);
        assert!(run(2, 16) == reference, "{name}: 2 threads differ from 1");
        assert!(
            run(2, 7) == reference,
            "{name}: tile size changes the image"
        );
    }
}

#[test]
fn every_cse168_scene_parses_strictly_and_renders() {
    let Some(hw1) = course_dir() else { return };
    let root = hw1.parent().unwrap().to_path_buf();
    for hw in ["hw2", "hw3", "hw4"] {
        for path in scenes(&root.join(hw)) {
            let name = format!("{hw}/{}", path.file_name().unwrap().to_string_lossy());
            let loaded = load(&path, ParseOptions { strict: true })
                .unwrap_or_else(|e| panic!("{name} must parse in strict mode: {e}"));
            assert!(loaded.warnings.is_empty(), "{name}: {:?}", loaded.warnings);
            let scene = loaded.scene;
            assert!(!scene.emitters.is_empty(), "{name} has area lights");
            // One sample per pixel keeps the suite quick; the images are checked for being
            // lit (finite, non-negative, not all black), not for convergence.
            let opts = RenderOptions {
                spp: Some(1),
                ..Default::default()
            };
            let (img, _) = render(&scene, &opts, &|_, _| {}, None).unwrap();
            assert!(
                img.pixels
                    .iter()
                    .all(|p| p.is_finite() && p.min_element() >= 0.0),
                "{name}"
            );
            let lit = img.pixels.iter().filter(|p| p.max_element() > 0.01).count();
            assert!(
                lit * 100 > img.pixels.len(),
                "{name}: only {lit} lit pixels"
            );
        }
    }
}
