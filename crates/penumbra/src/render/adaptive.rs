//! Adaptive sampling (`docs/adaptive.md`): each pixel stops taking samples once the estimated
//! relative error of its neighbourhood is below a target. The estimate compares the mean of
//! all a pixel's samples with the mean of its even passes' samples (two interleaved
//! half-buffers, as Dammertz et al. 2010 and Cycles do), so it needs nothing but sums. The
//! decisions are made between passes, every [`DECISION_PASSES`] passes, from the accumulated
//! sums alone: the image is the same bit for bit however the work was split.

use super::accum::PASS_SAMPLES;
use crate::error::{Error, Result};
use crate::sampling::SamplerKind;
use crate::scene::Scene;

/// Passes between two decisions: a decision needs both half-buffers to hold the same number
/// of samples, which they do after every even number of passes.
pub const DECISION_PASSES: usize = 2;

/// The default `min_spp`: the first decision, two passes (the estimate needs both halves).
pub const DEFAULT_MIN_SPP: u32 = DECISION_PASSES as u32 * PASS_SAMPLES;

/// The floor `F` of the relative error's denominator `sqrt(I^2 + F^2)`: below about this
/// radiance the error counts as absolute, so that black and near-black pixels converge. It
/// is the square root of the 1e-2 that the relative MSE of the benchmarks adds to `ref^2`
/// (`bench/suite/metrics.py`), so that the estimate is that metric's per-pixel form.
pub const DARK_FLOOR: f64 = 0.1;

/// The window's radius: a pixel's error is the RMS over the (2r+1)^2 pixels around it, and
/// it stops only when every pixel of its own window has such an error below the target.
pub const WINDOW_RADIUS: usize = 1;

/// What adaptive sampling aims at: the most samples per pixel is the render's `spp`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// The relative error (RMS over a pixel's window) below which a pixel stops.
    pub noise_target: f64,
    /// Samples every pixel takes before it may stop.
    pub min_spp: u32,
}

impl Adaptive {
    /// Settings for a render of at most `max_spp` samples per pixel, refused with a message
    /// when `noise_target` is not in (0, 1) or `min_spp` is 0 or above `max_spp`. `min_spp`
    /// defaults to [`DEFAULT_MIN_SPP`] (or `max_spp`, if that is fewer).
    pub fn new(noise_target: f64, min_spp: Option<u32>, max_spp: u32) -> Result<Adaptive, String> {
        if !(noise_target > 0.0 && noise_target < 1.0) {
            return Err(format!(
                "the noise target must be a relative error above 0 and below 1 (0.05 is 5 %), \
                 got {noise_target}"
            ));
        }
        let min_spp = min_spp.unwrap_or(DEFAULT_MIN_SPP.min(max_spp));
        if min_spp == 0 {
            return Err("the minimum samples per pixel must be at least 1".into());
        }
        if min_spp > max_spp {
            return Err(format!(
                "the minimum samples per pixel ({min_spp}) is more than the maximum ({max_spp})"
            ));
        }
        Ok(Adaptive {
            noise_target,
            min_spp,
        })
    }
}

/// Refuses adaptive sampling of `scene` at `spp` samples per pixel with a sampler whose first
/// samples do not cover the pixel: the stratified sampler, whose strata follow rows over the
/// whole spp, so that a pixel stopped early would have sampled only the top of its area.
pub fn check_sampler(scene: &Scene, spp: u32) -> Result<()> {
    if scene.settings.sampler == SamplerKind::Stratified && spp > 1 {
        return Err(Error::Unsupported(
            "adaptive sampling needs the Sobol sampler (`sampler sobol`): the stratified \
             sampler lays its strata over all the samples in rows, so a pixel that stopped \
             early would have sampled only the top of its area"
                .into(),
        ));
    }
    Ok(())
}

/// Per-pixel state of an adaptive render: the half-buffer, the samples taken and whether the
/// pixel still takes samples.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveState {
    /// The settings.
    pub settings: Adaptive,
    /// Per pixel, row-major: the sum of the samples of its even passes (pass index even).
    pub half: Vec<[f64; 3]>,
    /// Per pixel: the samples taken.
    pub counts: Vec<u32>,
    /// Per pixel: whether it still takes samples (a pixel that stopped never starts again).
    pub active: Vec<bool>,
}

impl AdaptiveState {
    /// The state before any sample: every pixel active.
    pub fn new(settings: Adaptive, pixels: usize) -> Self {
        AdaptiveState {
            settings,
            half: vec![[0.0; 3]; pixels],
            counts: vec![0; pixels],
            active: vec![true; pixels],
        }
    }

    /// The fraction of pixels that have stopped.
    pub fn converged_fraction(&self) -> f64 {
        let stopped = self.active.iter().filter(|a| !**a).count();
        stopped as f64 / self.active.len().max(1) as f64
    }

    /// Whether every pixel has stopped.
    pub fn all_converged(&self) -> bool {
        !self.active.contains(&true)
    }

    /// Stops the active pixels whose window has converged, from the image's sums `sums`
    /// (`width` wide). Called between passes, after an even number of them.
    pub fn decide(&mut self, sums: &[[f64; 3]], width: u32) {
        let windows = self.window_errors(sums, width);
        let (w, r) = (width as usize, WINDOW_RADIUS);
        let h = sums.len() / w.max(1);
        let target = self.settings.noise_target;
        let mut stop = vec![false; self.active.len()];
        for (p, s) in stop.iter_mut().enumerate() {
            if !self.active[p] || self.counts[p] < self.settings.min_spp {
                continue;
            }
            let (x, y) = (p % w, p / w);
            *s = (y.saturating_sub(r)..(y + r + 1).min(h)).all(|qy| {
                (x.saturating_sub(r)..(x + r + 1).min(w)).all(|qx| windows[qy * w + qx] <= target)
            });
        }
        for (a, s) in self.active.iter_mut().zip(stop) {
            *a &= !s;
        }
    }

    /// Per pixel, the RMS of [`pixel_error`] over its window (clipped at the image's edges):
    /// infinite where a pixel of the window has no estimate.
    pub fn window_errors(&self, sums: &[[f64; 3]], width: u32) -> Vec<f64> {
        let squares: Vec<f64> = (0..sums.len())
            .map(|p| {
                pixel_error(sums[p], self.half[p], self.counts[p]).map_or(f64::INFINITY, |e| e * e)
            })
            .collect();
        let (w, r) = (width as usize, WINDOW_RADIUS);
        let h = sums.len() / w.max(1);
        (0..sums.len())
            .map(|p| {
                let (x, y) = (p % w, p / w);
                let (mut sum, mut n) = (0.0, 0);
                for qy in y.saturating_sub(r)..(y + r + 1).min(h) {
                    for qx in x.saturating_sub(r)..(x + r + 1).min(w) {
                        sum += squares[qy * w + qx];
                        n += 1;
                    }
                }
                (sum / n as f64).sqrt()
            })
            .collect()
    }

    /// The active pixels, at most `budget` of them: those with the largest window errors
    /// (ties to the lower index), for the last passes of a render short of time.
    pub fn largest_errors(&self, sums: &[[f64; 3]], width: u32, budget: usize) -> Vec<bool> {
        let windows = self.window_errors(sums, width);
        let mut order: Vec<usize> = (0..self.active.len()).filter(|&p| self.active[p]).collect();
        order.sort_by(|&a, &b| windows[b].total_cmp(&windows[a]).then(a.cmp(&b)));
        let mut mask = vec![false; self.active.len()];
        for &p in order.iter().take(budget) {
            mask[p] = true;
        }
        mask
    }
}

/// A pixel's estimated relative error from the sum `sum` of its `n` samples and the sum
/// `half` of those of its even passes (`n / 2` of them):
///
/// `e = sqrt(1/3 * sum over R, G, B of (I - A)^2 / (I^2 + F^2))`,
///
/// `I = sum / n` (the pixel's mean), `A = half / (n / 2)` (the even half's mean), `F` the
/// [`DARK_FLOOR`]. As `I - A` is half the difference of two independent means of `n / 2`
/// samples, its square estimates the variance of `I`. `None` unless both halves hold the same
/// number of samples (`n` a positive multiple of two passes).
pub fn pixel_error(sum: [f64; 3], half: [f64; 3], n: u32) -> Option<f64> {
    let period = DECISION_PASSES as u32 * PASS_SAMPLES;
    if n == 0 || !n.is_multiple_of(period) {
        return None;
    }
    let (n, k) = (n as f64, (n / 2) as f64);
    let mut total = 0.0;
    for c in 0..3 {
        let (i, a) = (sum[c] / n, half[c] / k);
        total += (i - a) * (i - a) / (i * i + DARK_FLOOR * DARK_FLOOR);
    }
    Some((total / 3.0).sqrt())
}

#[cfg(test)]
mod tests;
