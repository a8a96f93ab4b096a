//! The accumulation buffer: per-pixel sums of radiance samples, added pass by pass in a fixed
//! order so that the image is the same bit for bit however the work was split (threads, tiles,
//! machines, interruptions).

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
    /// Samples per pixel accumulated (the same for every pixel: whole passes only).
    pub samples: u32,
    /// The AOVs' sums, when the render asks for AOVs (`None`: no buffer at all).
    pub aov: Option<AovSums>,
}

impl Accumulator {
    /// An empty buffer.
    pub fn new(width: u32, height: u32) -> Self {
        Accumulator::with_aovs(width, height, AovSet::NONE)
    }

    /// An empty buffer with sums for the AOVs `aovs` (none allocated when it is empty).
    pub fn with_aovs(width: u32, height: u32, aovs: AovSet) -> Self {
        let pixels = width as usize * height as usize;
        Accumulator {
            width,
            height,
            sums: vec![[0.0; 3]; pixels],
            samples: 0,
            aov: (!aovs.is_empty()).then(|| AovSums::new(aovs, pixels, false)),
        }
    }

    /// The AOVs summed (empty without).
    pub fn aovs(&self) -> AovSet {
        self.aov.as_ref().map_or(AovSet::NONE, AovSums::set)
    }

    /// Adds one tile's sums of the current pass.
    pub fn add(&mut self, t: &TileSums) {
        let tw = (t.tile.x1 - t.tile.x0) as usize;
        for (row, chunk) in t.sums.chunks(tw).enumerate() {
            let start = (t.tile.y0 as usize + row) * self.width as usize + t.tile.x0 as usize;
            for (dst, src) in self.sums[start..start + tw].iter_mut().zip(chunk) {
                for c in 0..3 {
                    dst[c] += src[c];
                }
            }
        }
        if let (Some(a), Some(b)) = (&mut self.aov, &t.aov) {
            a.add_tile(self.width, t.tile, b);
        }
    }

    /// The mean radiance per pixel so far (black before any pass).
    pub fn image(&self) -> Image {
        let n = self.samples.max(1) as f64;
        Image {
            width: self.width,
            height: self.height,
            pixels: self
                .sums
                .iter()
                .map(|s| Vec3::new((s[0] / n) as f32, (s[1] / n) as f32, (s[2] / n) as f32))
                .collect(),
        }
    }

    /// The beauty and the AOVs so far (the AOVs asked for; none without).
    pub fn aov_image(&self) -> AovImage {
        match &self.aov {
            Some(aov) => AovImage::resolve(self.image(), &self.sums, aov, self.samples),
            None => AovImage {
                beauty: self.image(),
                planes: Vec::new(),
            },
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
