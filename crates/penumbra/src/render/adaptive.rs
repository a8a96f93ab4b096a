//! Adaptive sampling (`docs/adaptive.md`): each pixel stops taking samples once its
//! estimated relative error, and that of every pixel around it, is below a target. The
//! estimate is the spread of the pixel's pass means (batch means: each canonical pass of 16
//! samples is one batch), so it needs nothing but per-pixel sums of the passes and of their
//! squares. The decisions are made between passes, every [`DECISION_PASSES`] passes, from the
//! accumulated sums alone: the image is the same bit for bit however the work was split.

use super::accum::PASS_SAMPLES;
use crate::error::{Error, Result};
use crate::sampling::SamplerKind;
use crate::scene::Scene;

/// Passes between two decisions: the first decision needs two passes (the spread of one pass
/// mean is unknown), and later ones come as often, so that a pixel stops within 32 samples of
/// converging.
pub const DECISION_PASSES: usize = 2;

/// The default `min_spp`: the first decision, two passes.
pub const DEFAULT_MIN_SPP: u32 = DECISION_PASSES as u32 * PASS_SAMPLES;

/// The floor `F` of the relative error's denominator `sqrt(I^2 + F^2)`: below about this
/// radiance the error counts as absolute, so that black and near-black pixels converge. It
/// is the square root of the 1e-2 that the relative MSE of the benchmarks adds to `ref^2`
/// (`bench/suite/metrics.py`), so that the estimate is that metric's per-pixel form.
pub const DARK_FLOOR: f64 = 0.1;

/// The window's radius: a pixel stops only when every pixel of the (2r+1)^2 window around it
/// (clipped at the image's edges) has an estimated error below the target, so that noise is
/// not left in islands beside a converged border and one lucky estimate stops nothing alone.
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

/// Per-pixel state of an adaptive render: the sums of squared pass sums, the samples taken and
/// whether the pixel still takes samples.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveState {
    /// The settings.
    pub settings: Adaptive,
    /// Per pixel, row-major: the sum over the passes of the square of each pass's sum (per
    /// channel), for the spread of the pass means.
    pub squares: Vec<[f64; 3]>,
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
            squares: vec![[0.0; 3]; pixels],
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
        let target = self.settings.noise_target;
        for (p, a) in self.active.iter_mut().enumerate() {
            if self.counts[p] >= self.settings.min_spp && windows[p] <= target {
                *a = false;
            }
        }
    }

    /// Per pixel, the largest [`pixel_error`] over its window (clipped at the image's edges):
    /// infinite where a pixel of the window has no estimate. A pixel stops when this is below
    /// the target.
    pub fn window_errors(&self, sums: &[[f64; 3]], width: u32) -> Vec<f64> {
        let errors: Vec<f64> = (0..sums.len())
            .map(|p| pixel_error(sums[p], self.squares[p], self.counts[p]).unwrap_or(f64::INFINITY))
            .collect();
        let (w, r) = (width as usize, WINDOW_RADIUS);
        let h = sums.len() / w.max(1);
        (0..sums.len())
            .map(|p| {
                let (x, y) = (p % w, p / w);
                let mut most = 0.0f64;
                for qy in y.saturating_sub(r)..(y + r + 1).min(h) {
                    for qx in x.saturating_sub(r)..(x + r + 1).min(w) {
                        most = most.max(errors[qy * w + qx]);
                    }
                }
                most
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
/// `squares` of its passes' sums squared, `k = n / 16` passes of 16 samples each:
///
/// `e = sqrt(1/3 * sum over R, G, B of V / (I^2 + F^2))`, `V = (squares - sum^2 / k) /
/// ((k - 1) k 16^2)`,
///
/// `I = sum / n` (the pixel's mean), `F` the [`DARK_FLOOR`]. `V` is the sample variance of the
/// `k` pass means over `k`: the variance of `I` estimated from the spread of independent
/// batches, with `k - 1` degrees of freedom (after two passes it is the two-half-buffer
/// estimate of Dammertz et al. and Cycles; every pass after adds one). `None` unless `n` is a
/// positive multiple of two passes (every pass whole, at least two).
pub fn pixel_error(sum: [f64; 3], squares: [f64; 3], n: u32) -> Option<f64> {
    let period = DECISION_PASSES as u32 * PASS_SAMPLES;
    if n == 0 || !n.is_multiple_of(period) {
        return None;
    }
    let k = (n / PASS_SAMPLES) as f64;
    let batch = PASS_SAMPLES as f64;
    let mut total = 0.0;
    for c in 0..3 {
        let i = sum[c] / n as f64;
        let spread = (squares[c] - sum[c] * sum[c] / k).max(0.0) / (k - 1.0);
        let variance = spread / (k * batch * batch);
        total += variance / (i * i + DARK_FLOOR * DARK_FLOOR);
    }
    Some((total / 3.0).sqrt())
}

/// What a progress display adds under adaptive sampling: the fraction of the pixels that
/// have stopped, the same words on the command line and in Python.
pub fn progress_note(converged_fraction: f64) -> String {
    format!(", {:.1} % of pixels converged", 100.0 * converged_fraction)
}

#[cfg(test)]
mod tests;
