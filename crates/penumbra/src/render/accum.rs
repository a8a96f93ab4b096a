//! The accumulation buffer: per-pixel sums of radiance samples, added pass by pass in a fixed
//! order so that the image is the same bit for bit however the work was split (threads, tiles,
//! machines, interruptions).

use super::adaptive::{Adaptive, AdaptiveState};
use super::Tile;
use crate::aov::{AovImage, AovSet, AovSums};
use crate::film::Image;
use crate::math::Vec3;
use std::ops::Range;

/// Samples per pass: passes are the unit of progress, checkpoints and distributed tasks.
pub const PASS_SAMPLES: u32 = 16;

/// The canonical passes of a render of `spp` samples per pixel.
pub fn passes(spp: u32) -> Vec<Range<u32>> {
    (0..spp.div_ceil(PASS_SAMPLES))
        .map(|p| p * PASS_SAMPLES..((p + 1) * PASS_SAMPLES).min(spp))
        .collect()
}

/// Sums of one tile for one pass, row-major within the tile.
#[derive(Clone, Debug, PartialEq)]
pub struct TileSums {
    /// The tile.
    pub tile: Tile,
    /// Per pixel: the sum of the pass's samples, each summed in sample order in f64.
    pub sums: Vec<[f64; 3]>,
    /// Rays traced.
    pub rays: u64,
    /// The AOVs' sums of the same samples, when the render asks for AOVs.
    pub aov: Option<AovSums>,
}

/// Per-pixel sums over the passes done so far.
#[derive(Clone, Debug, PartialEq)]
pub struct Accumulator {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Per pixel, row-major.
    pub sums: Vec<[f64; 3]>,
    /// Samples per pixel of the passes accumulated (whole passes only): every pixel's count,
    /// or with adaptive sampling the most any pixel can have taken.
    pub samples: u32,
    /// The AOVs' sums, when the render asks for AOVs (`None`: no buffer at all).
    pub aov: Option<AovSums>,
    /// Adaptive sampling's sums of squared pass sums and per-pixel counts (`None`: every
    /// pixel takes every pass).
    pub adaptive: Option<AdaptiveState>,
}

impl Accumulator {
    /// An empty buffer.
    pub fn new(width: u32, height: u32) -> Self {
        Accumulator::with_aovs(width, height, AovSet::NONE)
    }

    /// An empty buffer with sums for the AOVs `aovs` (none allocated when it is empty).
    pub fn with_aovs(width: u32, height: u32, aovs: AovSet) -> Self {
        Accumulator::with_options(width, height, aovs, None)
    }

    /// An empty buffer with sums for the AOVs `aovs` and, with `adaptive`, the state of
    /// adaptive sampling.
    pub fn with_options(width: u32, height: u32, aovs: AovSet, adaptive: Option<Adaptive>) -> Self {
        let pixels = width as usize * height as usize;
        Accumulator {
            width,
            height,
            sums: vec![[0.0; 3]; pixels],
            samples: 0,
            aov: (!aovs.is_empty()).then(|| AovSums::new(aovs, pixels, false)),
            adaptive: adaptive.map(|a| AdaptiveState::new(a, pixels)),
        }
    }

    /// The adaptive settings (`None` without adaptive sampling).
    pub fn adaptive_settings(&self) -> Option<Adaptive> {
        self.adaptive.as_ref().map(|a| a.settings)
    }

    /// Samples taken by pixel `p` (row-major).
    pub fn pixel_samples(&self, p: usize) -> u32 {
        self.adaptive.as_ref().map_or(self.samples, |a| a.counts[p])
    }

    /// Samples taken by all pixels together.
    pub fn total_samples(&self) -> u64 {
        match &self.adaptive {
            Some(a) => a.counts.iter().map(|&n| n as u64).sum(),
            None => self.sums.len() as u64 * self.samples as u64,
        }
    }

    /// Whether every pixel has stopped (adaptive sampling only; false without).
    pub fn all_converged(&self) -> bool {
        self.adaptive
            .as_ref()
            .is_some_and(AdaptiveState::all_converged)
    }

    /// Adds one tile's sums of a canonical pass (and, with adaptive sampling, their squares to
    /// the sums of squared pass sums; a stopped pixel's sums are 0 and add nothing).
    pub fn add_in_pass(&mut self, t: &TileSums) {
        self.add(t);
        if let Some(a) = &mut self.adaptive {
            add_tile_squares(&mut a.squares, self.width, t);
        }
    }

    /// Ends the canonical pass `pass`, whose tiles were all added, rendered for the pixels of
    /// `mask` (all without one).
    pub fn end_pass(&mut self, pass: &Range<u32>, mask: Option<&[bool]>) {
        self.samples += pass.len() as u32;
        if let Some(a) = &mut self.adaptive {
            let n = pass.len() as u32;
            for (p, c) in a.counts.iter_mut().enumerate() {
                if mask.is_none_or(|m| m[p]) {
                    *c += n;
                }
            }
        }
    }

    /// Takes adaptive sampling's decision if one is due: after a positive, even number of
    /// passes ([`DECISION_PASSES`](super::adaptive::DECISION_PASSES)), the active pixels whose
    /// window has converged stop. Returns whether it decided (false without adaptive
    /// sampling). Every render that samples adaptively, local or assembled from distributed
    /// tasks, decides here, so that the same sums stop the same pixels.
    pub fn decide_if_due(&mut self) -> bool {
        let passes_done = self.samples.div_ceil(PASS_SAMPLES) as usize;
        let due = passes_done > 0 && passes_done.is_multiple_of(super::adaptive::DECISION_PASSES);
        match &mut self.adaptive {
            Some(a) if due => {
                a.decide(&self.sums, self.width);
                true
            }
            _ => false,
        }
    }

    /// The AOVs summed (empty without).
    pub fn aovs(&self) -> AovSet {
        self.aov.as_ref().map_or(AovSet::NONE, AovSums::set)
    }

    /// Adds one tile's sums of the current pass.
    pub fn add(&mut self, t: &TileSums) {
        add_tile_sums(&mut self.sums, self.width, t);
        if let (Some(a), Some(b)) = (&mut self.aov, &t.aov) {
            a.add_tile(self.width, t.tile, b);
        }
    }

    /// The mean radiance per pixel so far (black before any pass).
    pub fn image(&self) -> Image {
        let mean = |s: &[f64; 3], n: u32| {
            let n = n.max(1) as f64;
            Vec3::new((s[0] / n) as f32, (s[1] / n) as f32, (s[2] / n) as f32)
        };
        let pixels = match &self.adaptive {
            Some(a) => self
                .sums
                .iter()
                .zip(&a.counts)
                .map(|(s, &n)| mean(s, n))
                .collect(),
            None => self.sums.iter().map(|s| mean(s, self.samples)).collect(),
        };
        Image {
            width: self.width,
            height: self.height,
            pixels,
        }
    }

    /// Each pixel's samples, row-major.
    pub fn sample_counts(&self) -> Vec<u32> {
        match &self.adaptive {
            Some(a) => a.counts.clone(),
            None => vec![self.samples; self.sums.len()],
        }
    }

    /// The beauty and the AOVs so far (the AOVs asked for; none without).
    pub fn aov_image(&self) -> AovImage {
        match &self.aov {
            Some(aov) => AovImage::resolve(self.image(), &self.sums, aov, &self.sample_counts()),
            None => AovImage {
                beauty: self.image(),
                planes: Vec::new(),
            },
        }
    }
}

/// Adds the tile sums `t` into `dst`, an image's sums `width` wide.
fn add_tile_sums(dst: &mut [[f64; 3]], width: u32, t: &TileSums) {
    add_tile_with(dst, width, t, |v| v);
}

/// Adds the squares of the tile sums `t` into `dst`, an image's sums `width` wide.
fn add_tile_squares(dst: &mut [[f64; 3]], width: u32, t: &TileSums) {
    add_tile_with(dst, width, t, |v| v * v);
}

/// Adds `f` of each of the tile sums `t` into `dst`, an image's sums `width` wide.
fn add_tile_with(dst: &mut [[f64; 3]], width: u32, t: &TileSums, f: impl Fn(f64) -> f64) {
    let tw = (t.tile.x1 - t.tile.x0) as usize;
    for (row, chunk) in t.sums.chunks(tw).enumerate() {
        let start = (t.tile.y0 as usize + row) * width as usize + t.tile.x0 as usize;
        for (d, src) in dst[start..start + tw].iter_mut().zip(chunk) {
            for c in 0..3 {
                d[c] += f(src[c]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_cover_every_sample_once() {
        assert_eq!(passes(1), vec![0..1]);
        assert_eq!(passes(16), vec![0..16]);
        assert_eq!(passes(40), vec![0..16, 16..32, 32..40]);
    }
}
