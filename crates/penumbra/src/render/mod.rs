//! Rendering: the image is rendered in passes of [`PASS_SAMPLES`] samples per pixel; each
//! pass is cut into tiles, which every thread takes one after another, pass after pass
//! (`schedule.rs`), and a pass is added to the [`Accumulator`] once all its tiles are done. Every sample depends only on the scene, its pixel and index, and the seed, so
//! the image is the same bit for bit for any thread count, tile size or split of the passes.

mod accum;
pub mod adaptive;
mod camera_samples;
pub mod checkpoint;
pub mod limits;
pub mod progressive;
mod scene_hash;
mod schedule;
mod tile;

pub use accum::{passes, Accumulator, TileSums, PASS_SAMPLES};
pub use adaptive::Adaptive;
pub use checkpoint::{scene_hash, Checkpoint, RenderId};
pub use progressive::{Progressive, ProgressiveOptions, Stop};
pub use schedule::Timeline;
pub use tile::render_tile;

use crate::aov::{AovImage, AovSet};
use crate::error::{Error, Result};
use crate::film::Image;
use crate::integrator::Integrator;
use crate::scene::Scene;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

/// How to render (as opposed to what: that is in the scene).
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Worker threads; `None` uses all cores.
    pub threads: Option<usize>,
    /// Tile edge in pixels.
    pub tile_size: u32,
    /// Samples per pixel; `None` takes the scene's `spp`.
    pub spp: Option<u32>,
    /// Seed of the sample pattern.
    pub seed: u64,
    /// Bytes the image buffers of [`render`] may take (see [`limits`]); a larger image is
    /// refused with [`Error::ImageTooLarge`] before anything is allocated.
    pub max_memory: u64,
    /// The AOVs to make beside the beauty (none by default: then none of their work is done).
    pub aovs: AovSet,
    /// Adaptive sampling (`None` by default: every pixel takes `spp` samples); its most
    /// samples per pixel is [`RenderOptions::spp`].
    pub adaptive: Option<Adaptive>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            threads: None,
            tile_size: 16,
            spp: None,
            seed: 0,
            max_memory: limits::DEFAULT_MAX_MEMORY,
            aovs: AovSet::NONE,
            adaptive: None,
        }
    }
}

impl RenderOptions {
    /// Samples per pixel for `scene`.
    pub fn spp(&self, scene: &Scene) -> u32 {
        self.spp.unwrap_or(scene.settings.spp).max(1)
    }
}

/// What a render did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderStats {
    /// Rays traced (camera, shadow and secondary).
    pub rays: u64,
    /// Camera samples taken.
    pub samples: u64,
    /// Wall-clock seconds spent rendering (not loading).
    pub seconds: f64,
    /// Per worker thread, its idle seconds in the last [`TAIL_FRACTION`] of the frame (how
    /// well the work kept every core busy to the end).
    pub tail_idle: Vec<f64>,
}

/// The end of the frame whose idle time [`RenderStats::tail_idle`] reports: its last 5 %.
pub const TAIL_FRACTION: f64 = 0.05;

/// A rectangle of pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Left column.
    pub x0: u32,
    /// Top row.
    pub y0: u32,
    /// One past the right column.
    pub x1: u32,
    /// One past the bottom row.
    pub y1: u32,
}

impl Tile {
    /// Pixels in the tile.
    pub fn pixels(&self) -> usize {
        (self.x1 - self.x0) as usize * (self.y1 - self.y0) as usize
    }
}

/// The tiles covering a `width x height` image in row-major order.
pub fn tiles(width: u32, height: u32, size: u32) -> Vec<Tile> {
    let size = size.max(1);
    let mut out = Vec::new();
    for y0 in (0..height).step_by(size as usize) {
        for x0 in (0..width).step_by(size as usize) {
            out.push(Tile {
                x0,
                y0,
                x1: (x0 + size).min(width),
                y1: (y0 + size).min(height),
            });
        }
    }
    out
}

/// Runs `f` on a pool of `threads` threads (the global pool when `None`).
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        Some(n) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| Error::Unsupported(format!("cannot start {n} threads: {e}")))?
            .install(f)),
        None => Ok(f()),
    }
}

/// Renders `scene` completely. `progress(done, total)` counts tiles over all passes; setting
/// `cancel` stops the render at the next tile with [`Error::Cancelled`]. An image whose
/// buffers would take more than `options.max_memory` is refused with
/// [`Error::ImageTooLarge`].
pub fn render(
    scene: &Scene,
    options: &RenderOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: Option<&AtomicBool>,
) -> Result<(Image, RenderStats)> {
    let (acc, stats) = render_accumulated(scene, options, progress, cancel, None)?;
    Ok((acc.image(), stats))
}

/// [`render`] with the AOVs of `options.aovs` beside the beauty.
pub fn render_aovs(
    scene: &Scene,
    options: &RenderOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: Option<&AtomicBool>,
) -> Result<(AovImage, RenderStats)> {
    let (acc, stats) = render_accumulated(scene, options, progress, cancel, None)?;
    Ok((acc.aov_image(), stats))
}

/// [`render_aovs`] that, under adaptive sampling, sets `converged` as soon as the render
/// starts to the count of pixels that have stopped (updated between passes), for a
/// progress display to read; without adaptive sampling it stays unset.
pub fn render_aovs_reporting(
    scene: &Scene,
    options: &RenderOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: Option<&AtomicBool>,
    converged: &OnceLock<Arc<AtomicUsize>>,
) -> Result<(AovImage, RenderStats)> {
    let (acc, stats) = render_accumulated(scene, options, progress, cancel, Some(converged))?;
    Ok((acc.aov_image(), stats))
}

/// The accumulator of a complete render, as [`render`] describes it.
fn render_accumulated(
    scene: &Scene,
    options: &RenderOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
    cancel: Option<&AtomicBool>,
    converged: Option<&OnceLock<Arc<AtomicUsize>>>,
) -> Result<(Accumulator, RenderStats)> {
    if options.adaptive.is_some() {
        // Decisions between passes: the progressive loop, which makes them.
        let mut p = Progressive::new(scene, options)?;
        if let Some(c) = converged {
            let _ = c.set(p.converged_pixels());
        }
        return match p.run(&ProgressiveOptions::default(), progress, cancel)? {
            Stop::Cancelled => Err(Error::Cancelled),
            _ => {
                let stats = p.stats();
                Ok((p.into_accumulator(), stats))
            }
        };
    }
    let (w, h) = (scene.settings.width, scene.settings.height);
    limits::check_render(w, h, false, options.aovs, options.max_memory)
        .map_err(Error::ImageTooLarge)?;
    let integrator = Integrator::for_scene(scene)?;
    let spp = options.spp(scene);
    let all = passes(spp);
    let total = all.len() * tiles(w, h, options.tile_size).len();
    let done = AtomicUsize::new(0);
    let tick = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    let start = Instant::now();
    let mut acc = Accumulator::with_aovs(w, h, options.aovs);
    let mut timeline = Timeline::new();
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let next = |_| match cancelled() {
        true => schedule::Next::Abandon,
        false => schedule::Next::Continue,
    };
    let (added, rays) = with_threads(options.threads, || {
        schedule::run_passes(
            scene,
            &integrator,
            options,
            &mut acc,
            &all,
            None,
            &tick,
            &next,
            &mut timeline,
        )
    })?;
    if added < all.len() {
        return Err(Error::Cancelled);
    }
    let stats = RenderStats {
        rays,
        samples: w as u64 * h as u64 * spp as u64,
        seconds: start.elapsed().as_secs_f64(),
        tail_idle: timeline.tail_idle(TAIL_FRACTION),
    };
    Ok((acc, stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_the_image_exactly_once() {
        let (w, h) = (37, 20);
        let mut count = vec![0; (w * h) as usize];
        for t in tiles(w, h, 16) {
            for y in t.y0..t.y1 {
                for x in t.x0..t.x1 {
                    count[(y * w + x) as usize] += 1;
                }
            }
        }
        assert!(count.iter().all(|&c| c == 1));
    }
}
