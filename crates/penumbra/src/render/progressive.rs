//! Progressive rendering: canonical passes one after another, with periodic checkpoints, a
//! time limit and cancellation between tiles. A pass is added to the accumulator only once
//! all its tiles are done, so stopping at any moment leaves whole passes, and resuming from a
//! checkpoint continues the same sums in the same order as [`super::render`].

use super::adaptive::DECISION_PASSES;
use super::checkpoint::{Checkpoint, RenderId};
use super::schedule::{run_passes, Next, Timeline};
use super::{
    passes, tiles, with_threads, Accumulator, RenderOptions, RenderStats, PASS_SAMPLES,
    TAIL_FRACTION,
};
use crate::error::{Error, Result};
use crate::film::Image;
use crate::integrator::Integrator;
use crate::scene::Scene;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// When a progressive render stops early and where it saves itself.
#[derive(Clone, Debug, Default)]
pub struct ProgressiveOptions {
    /// Stop once this much time has passed (after at least one pass), abandoning the pass in
    /// flight: the accumulator keeps the passes completed before.
    pub time_limit: Option<Duration>,
    /// Write a checkpoint here between passes, every `checkpoint_every`.
    pub checkpoint: Option<PathBuf>,
    /// Minimum time between two checkpoints (zero: after every pass).
    pub checkpoint_every: Duration,
}

/// Why [`Progressive::run`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// Every pass is done.
    Complete,
    /// The time limit ran out.
    TimeLimit,
    /// The cancel flag was set.
    Cancelled,
}

/// A render that advances pass by pass and can be saved and resumed.
#[derive(Debug)]
pub struct Progressive<'s> {
    scene: &'s Scene,
    integrator: Integrator,
    options: RenderOptions,
    id: RenderId,
    acc: Accumulator,
    stats: RenderStats,
    checkpoints: u32,
    /// This session's work, for [`RenderStats::tail_idle`].
    timeline: Option<Timeline>,
    /// Pixels that have stopped (adaptive sampling), for progress reports during a run.
    converged: Arc<AtomicUsize>,
}

impl<'s> Progressive<'s> {
    /// A render of `scene` that has not started. An image whose buffers would take more than
    /// `options.max_memory` is refused with [`Error::ImageTooLarge`], as by [`super::render`];
    /// the checkpoints' extra copy is the caller's to count, as only it knows whether it keeps
    /// them.
    pub fn new(scene: &'s Scene, options: &RenderOptions) -> Result<Self> {
        let (w, h) = (scene.settings.width, scene.settings.height);
        let adaptive = options.adaptive.is_some();
        if adaptive {
            super::adaptive::check_sampler(scene, options.spp(scene))?;
        }
        super::limits::check_buffers(w, h, false, options.aovs, adaptive, options.max_memory)
            .map_err(Error::ImageTooLarge)?;
        let spp = options.spp(scene);
        Ok(Progressive {
            scene,
            integrator: Integrator::for_scene(scene)?,
            options: options.clone(),
            id: RenderId::new(scene, spp, options.seed),
            acc: Accumulator::with_options(w, h, options.aovs, options.adaptive),
            stats: RenderStats::default(),
            checkpoints: 0,
            timeline: None,
            converged: Arc::default(),
        })
    }

    /// Continues from `checkpoint` (read from `path`), refusing one written by another render
    /// (another scene, size, spp or seed), with other AOVs (it has the sums of its own) or
    /// other adaptive settings (its pixels stopped by its own).
    pub fn resume(
        scene: &'s Scene,
        options: &RenderOptions,
        checkpoint: Checkpoint,
        path: &str,
    ) -> Result<Self> {
        let mut p = Progressive::new(scene, options)?;
        checkpoint.check(path, &p.id)?;
        super::checkpoint::check_aovs(path, checkpoint.acc.aovs(), options.aovs)?;
        let got = checkpoint.acc.adaptive_settings();
        super::checkpoint::check_adaptive(path, got, options.adaptive)?;
        p.acc = checkpoint.acc;
        p.update_converged();
        Ok(p)
    }

    /// The render's identity (as written in its checkpoints).
    pub fn id(&self) -> &RenderId {
        &self.id
    }

    /// Samples per pixel done so far.
    pub fn samples_done(&self) -> u32 {
        self.acc.samples
    }

    /// Samples per pixel of the whole render.
    pub fn spp(&self) -> u32 {
        self.id.spp
    }

    /// True when every pass is done, or with adaptive sampling every pixel has stopped.
    pub fn is_complete(&self) -> bool {
        self.acc.samples >= self.id.spp || self.acc.all_converged()
    }

    /// The canonical passes still to do.
    pub fn remaining_passes(&self) -> Vec<Range<u32>> {
        if self.acc.all_converged() {
            return Vec::new();
        }
        passes(self.id.spp)
            .into_iter()
            .filter(|p| p.start >= self.acc.samples)
            .collect()
    }

    /// The number of pixels that have stopped (adaptive sampling; 0 without), shared with
    /// the render so that a progress report can read it while [`Progressive::run`] runs.
    pub fn converged_pixels(&self) -> Arc<AtomicUsize> {
        self.converged.clone()
    }

    fn update_converged(&self) {
        let n = self
            .acc
            .adaptive
            .as_ref()
            .map_or(0, |a| a.active.iter().filter(|a| !**a).count());
        self.converged.store(n, Ordering::Relaxed);
    }

    /// The pixels the next passes sample (adaptive sampling; `None`: all) and how many passes
    /// until the next decision. Short of time before `deadline`, the pixels of the largest
    /// estimated errors that the time left can serve, at the session's rate so far.
    fn next_chunk(
        &self,
        deadline: Option<Instant>,
        rate: Option<f64>,
    ) -> (Option<Vec<bool>>, usize) {
        let Some(a) = &self.acc.adaptive else {
            return (None, usize::MAX);
        };
        let next = self.acc.samples.div_ceil(PASS_SAMPLES) as usize;
        let chunk = DECISION_PASSES - next % DECISION_PASSES;
        let (Some(deadline), Some(seconds_per_sample), true) =
            (deadline, rate, next >= DECISION_PASSES)
        else {
            return (Some(a.active.clone()), chunk);
        };
        let left = deadline
            .saturating_duration_since(Instant::now())
            .as_secs_f64();
        let per_pixel = seconds_per_sample * (chunk as u32 * PASS_SAMPLES) as f64;
        let active = a.active.iter().filter(|a| **a).count();
        if per_pixel * active as f64 <= left {
            return (Some(a.active.clone()), chunk);
        }
        // Nine tenths of the time left, so that the chunk ends before the limit drops it.
        let budget = (0.9 * left / per_pixel.max(1e-12)) as usize;
        let mask = a.largest_errors(&self.acc.sums, self.acc.width, budget);
        (Some(mask), chunk)
    }

    /// The accumulator.
    pub fn accumulator(&self) -> &Accumulator {
        &self.acc
    }

    /// The accumulator, taken.
    pub fn into_accumulator(self) -> Accumulator {
        self.acc
    }

    /// The mean of the samples so far (black before the first pass).
    pub fn image(&self) -> Image {
        self.acc.image()
    }

    /// The beauty and the AOVs of the samples so far.
    pub fn aov_image(&self) -> crate::aov::AovImage {
        self.acc.aov_image()
    }

    /// What this session rendered (not counting work before a resume).
    pub fn stats(&self) -> RenderStats {
        RenderStats {
            tail_idle: self
                .timeline
                .as_ref()
                .map_or_else(Vec::new, |t| t.tail_idle(TAIL_FRACTION)),
            ..self.stats.clone()
        }
    }

    /// Checkpoints written by [`Progressive::run`] so far.
    pub fn checkpoints_written(&self) -> u32 {
        self.checkpoints
    }

    /// The current state as a checkpoint.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            id: self.id,
            acc: self.acc.clone(),
        }
    }

    /// Renders passes until done, the time limit, or `cancel`. `progress(done, total)` counts
    /// tiles of the passes that remained when it was called. Checkpoints are written between
    /// passes as `limits` says; the caller saves the final state if it wants one.
    pub fn run(
        &mut self,
        limits: &ProgressiveOptions,
        progress: &(dyn Fn(usize, usize) + Sync),
        cancel: Option<&AtomicBool>,
    ) -> Result<Stop> {
        self.run_at_most(limits, progress, cancel, usize::MAX)
    }

    /// Renders the next pass only (nothing when the render is complete); false when `cancel`
    /// stopped it, which leaves the accumulator as it was. Whoever shows a render as it
    /// sharpens takes [`Progressive::image`] after each.
    pub fn run_next_pass(&mut self, cancel: Option<&AtomicBool>) -> Result<bool> {
        let stop = self.run_at_most(&ProgressiveOptions::default(), &|_, _| {}, cancel, 1)?;
        Ok(stop == Stop::Complete)
    }

    /// [`Progressive::run`] over at most `max_passes` of the remaining passes; `Complete`
    /// when those are done.
    fn run_at_most(
        &mut self,
        limits: &ProgressiveOptions,
        progress: &(dyn Fn(usize, usize) + Sync),
        cancel: Option<&AtomicBool>,
        max_passes: usize,
    ) -> Result<Stop> {
        let start = Instant::now();
        let samples_before = self.acc.total_samples();
        let deadline = limits.time_limit.map(|d| start + d);
        let mut remaining = self.remaining_passes();
        remaining.truncate(max_passes);
        let (w, h) = (self.scene.settings.width, self.scene.settings.height);
        let total = remaining.len() * tiles(w, h, self.options.tile_size).len();
        let done = AtomicUsize::new(0);
        let user_cancel = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
        let threads = self.options.threads;
        let mut timeline = self.timeline.take().unwrap_or_default();
        let result = with_threads(threads, || -> Result<Stop> {
            let mut remaining = &remaining[..];
            let mut last_checkpoint = Instant::now();
            while !remaining.is_empty() {
                let samples_at_start = self.acc.samples;
                let checkpoint_due = || {
                    limits.checkpoint.is_some()
                        && last_checkpoint.elapsed() >= limits.checkpoint_every
                };
                let late = || deadline.is_some_and(|d| Instant::now() >= d);
                // At least one pass is always rendered, so a time limit yields an image.
                let out_of_time = |added: usize| (samples_at_start > 0 || added > 0) && late();
                let next = |added: usize| {
                    if user_cancel() || out_of_time(added) {
                        Next::Abandon
                    } else if late() || (added > 0 && checkpoint_due()) {
                        // Late before any pass: the passes started (the first at least) finish.
                        Next::Drain
                    } else {
                        Next::Continue
                    }
                };
                let tick = || {
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                };
                // A checkpoint after every pass: one pass a run (a barrier at each).
                let run = match limits.checkpoint.is_some() && limits.checkpoint_every.is_zero() {
                    true => &remaining[..1],
                    false => remaining,
                };
                // Adaptive sampling: runs end at decisions, which change the pixels sampled.
                let taken = self.acc.total_samples() - samples_before;
                let rate = (taken > 0).then(|| start.elapsed().as_secs_f64() / taken as f64);
                let (mask, chunk) = self.next_chunk(deadline, rate);
                if mask.as_ref().is_some_and(|m| !m.contains(&true)) {
                    // Not one pixel fits in the time left.
                    return Ok(Stop::TimeLimit);
                }
                let run = &run[..run.len().min(chunk)];
                let (added, rays) = run_passes(
                    self.scene,
                    &self.integrator,
                    &self.options,
                    &mut self.acc,
                    run,
                    mask.as_deref(),
                    &tick,
                    &next,
                    &mut timeline,
                );
                self.stats.rays += rays;
                remaining = &remaining[added..];
                if added > 0 && self.acc.decide_if_due() {
                    self.update_converged();
                    if self.acc.all_converged() {
                        remaining = &[];
                    }
                }
                if let Some(path) = &limits.checkpoint {
                    if added > 0 && checkpoint_due() && !self.is_complete() {
                        self.checkpoint().write(path)?;
                        self.checkpoints += 1;
                        last_checkpoint = Instant::now();
                    }
                }
                if user_cancel() && !remaining.is_empty() {
                    return Ok(Stop::Cancelled);
                }
                if out_of_time(added) && !remaining.is_empty() {
                    return Ok(Stop::TimeLimit);
                }
            }
            Ok(Stop::Complete)
        });
        self.timeline = Some(timeline);
        let result = result?;
        self.stats.seconds += start.elapsed().as_secs_f64();
        // This session's samples only, like its rays and seconds.
        self.stats.samples += self.acc.total_samples() - samples_before;
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::test_scene::{load_str, ParseOptions};

    fn scene(spp: u32) -> Scene {
        let text = format!(
            "size 24 16\nspp {spp}\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 1 1 3 1 1 1\ndiffuse 1 0 0\n\
             specular 0.3 0.3 0.3\nsphere 0 0 0 1\nsphere 1.2 0.5 -1 0.6\n"
        );
        load_str("s", &text, ParseOptions::default()).unwrap().scene
    }

    fn bits(img: &Image) -> Vec<u32> {
        img.pixels
            .iter()
            .flat_map(|p| p.to_array())
            .map(f32::to_bits)
            .collect()
    }

    #[test]
    fn stopped_and_resumed_equals_uninterrupted() {
        let s = scene(40);
        let opts = RenderOptions {
            tile_size: 8,
            ..Default::default()
        };
        let (want, _) = super::super::render(&s, &opts, &|_, _| {}, None).unwrap();
        // Cancel after the first pass's first tile: the pass in flight is dropped.
        let cancel = AtomicBool::new(false);
        let mut p = Progressive::new(&s, &opts).unwrap();
        let calls = AtomicUsize::new(0);
        let tick = |_, _| {
            if calls.fetch_add(1, Ordering::Relaxed) == 8 {
                cancel.store(true, Ordering::Relaxed);
            }
        };
        let stop = p
            .run(&ProgressiveOptions::default(), &tick, Some(&cancel))
            .unwrap();
        assert_eq!(stop, Stop::Cancelled);
        assert!(
            p.samples_done() < 40 && p.samples_done().is_multiple_of(16),
            "{}",
            p.samples_done()
        );
        // Through the bytes of a checkpoint, with another tile size and thread count.
        let c = Checkpoint::from_bytes("c", &p.checkpoint().to_bytes()).unwrap();
        let opts2 = RenderOptions {
            tile_size: 5,
            threads: Some(1),
            ..opts.clone()
        };
        let resumed_spp = p.samples_done();
        let mut r = Progressive::resume(&s, &opts2, c, "c").unwrap();
        assert_eq!(
            r.run(&ProgressiveOptions::default(), &|_, _| {}, None)
                .unwrap(),
            Stop::Complete
        );
        assert_eq!(bits(&r.image()), bits(&want));
        // The resumed session's statistics count its own samples only.
        let pixels = (s.settings.width * s.settings.height) as u64;
        assert_eq!(r.stats().samples, pixels * (40 - resumed_spp) as u64);
        assert_eq!(p.stats().samples, pixels * resumed_spp as u64);
    }

    #[test]
    fn pass_by_pass_equals_uninterrupted() {
        let s = scene(40);
        let opts = RenderOptions::default();
        let (want, _) = super::super::render(&s, &opts, &|_, _| {}, None).unwrap();
        let mut p = Progressive::new(&s, &opts).unwrap();
        let cancel = AtomicBool::new(true);
        assert!(!p.run_next_pass(Some(&cancel)).unwrap());
        assert_eq!(p.samples_done(), 0, "a cancelled pass adds nothing");
        for want_done in [16, 32, 40] {
            assert!(p.run_next_pass(None).unwrap());
            assert_eq!(p.samples_done(), want_done);
        }
        assert!(p.is_complete());
        assert_eq!(bits(&p.image()), bits(&want));
    }

    #[test]
    fn resume_refuses_another_render() {
        let s = scene(32);
        let opts = RenderOptions::default();
        let c = Progressive::new(&s, &opts).unwrap().checkpoint();
        let other = RenderOptions {
            seed: 3,
            ..Default::default()
        };
        let e = Progressive::resume(&s, &other, c.clone(), "x.ckpt")
            .unwrap_err()
            .to_string();
        assert!(e.contains("seed 0 (this render: 3)"), "{e}");
        let e = Progressive::resume(&scene(48), &opts, c, "x.ckpt")
            .unwrap_err()
            .to_string();
        assert!(e.contains("spp 32 (this render: 48)"), "{e}");
    }

    #[test]
    fn time_limit_keeps_whole_passes_and_checkpoints_are_written() {
        let s = scene(160);
        let dir = std::env::temp_dir().join(format!("penumbra-progressive-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.ckpt");
        let mut p = Progressive::new(&s, &RenderOptions::default()).unwrap();
        let limits = ProgressiveOptions {
            time_limit: Some(Duration::ZERO),
            checkpoint: Some(path.clone()),
            checkpoint_every: Duration::ZERO,
        };
        assert_eq!(p.run(&limits, &|_, _| {}, None).unwrap(), Stop::TimeLimit);
        assert_eq!(p.samples_done(), 16, "one pass, then the limit");
        assert_eq!(p.checkpoints_written(), 1);
        let c = Checkpoint::read(&path).unwrap();
        assert_eq!(c, p.checkpoint());
        let limits = ProgressiveOptions {
            time_limit: None,
            ..limits
        };
        assert_eq!(p.run(&limits, &|_, _| {}, None).unwrap(), Stop::Complete);
        assert_eq!(
            p.checkpoints_written(),
            1 + 8,
            "after every pass but the last"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
