//! Adaptive sampling on the GPU (`--noise-target`, docs/adaptive.md): the kernels sample the
//! active pixels only and keep, beside a pixel's sum, the sum of its squared pass sums (passes
//! of 16 samples, as on the CPU); every 32 samples the host reads them back and decides which
//! pixels stop with the CPU's own code ([`AdaptiveState::decide`]: the estimate, its window
//! and its floor), then writes the pixels' flags back. Decisions come from the sums alone,
//! after whole samples, so that the image does not depend on how the samples were split into
//! dispatches, and a checkpoint carries the state.

use crate::adapter::Gpu;
use crate::error::Result;
use crate::upload;
use penumbra::render::adaptive::{AdaptiveState, DECISION_PASSES};
use penumbra::render::{Adaptive, PASS_SAMPLES};

/// The samples between decisions.
pub const DECISION_SAMPLES: u32 = DECISION_PASSES as u32 * PASS_SAMPLES;

/// Words a pixel's state takes on the device (`camera.wgsl`'s `adaptive_state`): the squared
/// pass sums (4), the pass in progress and the active flag (4).
pub const STATE_WORDS: usize = 8;

/// Index of a pixel's active flag among its [`STATE_WORDS`].
const FLAG: usize = 7;

/// An adaptive render's state: the device's buffer (a stand-in without adaptive sampling) and
/// the CPU's per-pixel state, whose counts and flags the host keeps.
pub struct GpuAdaptive {
    /// Binding 15 of every kernel.
    pub buffer: wgpu::Buffer,
    /// The settings, counts and flags (its squares are filled at each decision).
    pub state: Option<AdaptiveState>,
}

impl GpuAdaptive {
    /// Every pixel active, no sample taken (`settings` `None`: a 32-byte stand-in).
    pub fn new(gpu: &Gpu, settings: Option<Adaptive>, pixels: usize) -> Result<GpuAdaptive> {
        let state = settings.map(|s| AdaptiveState::new(s, pixels));
        let n = if state.is_some() { pixels } else { 1 };
        let buffer = upload::output(
            gpu,
            "adaptive sampling's state",
            (n * STATE_WORDS * 4) as u64,
        )?;
        let g = GpuAdaptive { buffer, state };
        if g.state.is_some() {
            let mut words = vec![0u32; pixels * STATE_WORDS];
            for p in 0..pixels {
                words[p * STATE_WORDS + FLAG] = 1.0f32.to_bits();
            }
            g.write(gpu, &words)?;
        }
        Ok(g)
    }

    /// The most samples the next dispatch may take after `done`: to the next decision.
    pub fn samples_to_decision(&self, done: u32) -> u32 {
        match self.state {
            Some(_) => DECISION_SAMPLES - done % DECISION_SAMPLES,
            None => u32::MAX,
        }
    }

    /// Whether every pixel has stopped.
    pub fn all_converged(&self) -> bool {
        self.state.as_ref().is_some_and(|s| s.all_converged())
    }

    /// The fraction of pixels that have stopped (`None` without adaptive sampling).
    pub fn converged_fraction(&self) -> Option<f64> {
        self.state.as_ref().map(|s| s.converged_fraction())
    }

    /// Brings the active pixels' counts to `done` samples.
    pub fn count(&mut self, done: u32) {
        if let Some(s) = &mut self.state {
            for (n, &a) in s.counts.iter_mut().zip(&s.active) {
                if a {
                    *n = done;
                }
            }
        }
    }

    /// Whether a decision is due after `done` whole samples.
    pub fn decision_due(&self, done: u32) -> bool {
        self.state.is_some() && done > 0 && done.is_multiple_of(DECISION_SAMPLES)
    }

    /// After `done` whole samples, a decision due ([`Self::decision_due`]): stops the active
    /// pixels whose window has converged (the image's sums `sums`, `width` wide) and tells
    /// the device.
    pub fn decide(&mut self, gpu: &Gpu, sums: &[[f64; 3]], width: u32, done: u32) -> Result<()> {
        self.count(done);
        let mut words = self.words(gpu)?;
        let Some(s) = &mut self.state else {
            return Ok(());
        };
        for (p, q) in s.squares.iter_mut().enumerate() {
            let w = &words[p * STATE_WORDS..];
            *q = [0, 1, 2].map(|c| f32::from_bits(w[c]) as f64);
        }
        let before = s.active.clone();
        s.decide(sums, width);
        if before != s.active {
            for (p, &a) in s.active.iter().enumerate() {
                if !a {
                    words[p * STATE_WORDS + FLAG] = 0;
                }
            }
            self.write(gpu, &words)?;
        }
        Ok(())
    }

    /// The device's state, [`STATE_WORDS`] a pixel (for a checkpoint).
    pub fn words(&self, gpu: &Gpu) -> Result<Vec<u32>> {
        let pixels = self.state.as_ref().map_or(0, |s| s.active.len());
        let bytes = upload::read_back(gpu, &self.buffer, (pixels * STATE_WORDS * 4) as u64)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// Goes on from a checkpoint's device state `words` and counts.
    pub fn resume(&mut self, gpu: &Gpu, words: &[u32], counts: &[u32]) -> Result<()> {
        if let Some(s) = &mut self.state {
            s.counts.copy_from_slice(counts);
            for (p, a) in s.active.iter_mut().enumerate() {
                *a = words[p * STATE_WORDS + FLAG] != 0;
            }
            self.write(gpu, words)?;
        }
        Ok(())
    }

    fn write(&self, gpu: &Gpu, words: &[u32]) -> Result<()> {
        gpu.scoped("writing adaptive sampling's state", || {
            gpu.queue
                .write_buffer(&self.buffer, 0, bytemuck::cast_slice(words))
        })
    }

    /// Each pixel's samples after `done` whole ones (all `done` without adaptive sampling).
    pub fn counts(&self, pixels: usize, done: u32) -> Vec<u32> {
        match &self.state {
            Some(s) => (s.counts.iter().zip(&s.active))
                .map(|(&n, &a)| if a { done } else { n })
                .collect(),
            None => vec![done; pixels],
        }
    }
}
