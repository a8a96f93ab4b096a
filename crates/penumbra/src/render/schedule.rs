//! Work for the threads: every (pass, tile) of a run of passes is handed out from one counter,
//! pass after pass, to every thread of the pool, so that no thread waits at the end of a
//! pass for the others (a barrier per pass left all but one thread idle while the last tiles
//! of each pass finished). The image stays the same bit for bit: a pass is added to the
//! accumulator only once all its tiles are done, passes in order, so every pixel sums its
//! passes in the canonical order, and stopping leaves whole passes.
//!
//! Threads run at most one pass ahead of the first unfinished one, which bounds the tile sums
//! waiting to be added to two passes' worth; a thread that would run further waits, and its
//! wait counts as idle in the [`Timeline`].

use super::{render_tile, tiles, Accumulator, RenderOptions, TileSums};
use crate::integrator::Integrator;
use crate::scene::Scene;
use std::collections::VecDeque;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Instant;

/// When each thread worked during a render: the busy intervals of every thread, in seconds
/// from the render's start, for the idle time at the end of the frame.
#[derive(Clone, Debug)]
pub struct Timeline {
    start: Instant,
    /// Per thread (by its index in the pool), its (start, end) of each piece of work.
    busy: Vec<Vec<(f64, f64)>>,
}

impl Timeline {
    /// A timeline starting now.
    pub fn new() -> Self {
        Timeline {
            start: Instant::now(),
            busy: Vec::new(),
        }
    }

    fn record(&mut self, thread: usize, intervals: Vec<(f64, f64)>) {
        if self.busy.len() <= thread {
            self.busy.resize(thread + 1, Vec::new());
        }
        self.busy[thread].extend(intervals);
    }

    /// Each thread's idle seconds within the last `fraction` of the frame, the frame running
    /// from the start to the end of the last piece of work of any thread; empty before any
    /// work.
    pub fn tail_idle(&self, fraction: f64) -> Vec<f64> {
        let end = self
            .busy
            .iter()
            .flatten()
            .map(|&(_, e)| e)
            .fold(0.0, f64::max);
        let from = end * (1.0 - fraction);
        self.busy
            .iter()
            .map(|intervals| {
                let busy: f64 = intervals
                    .iter()
                    .map(|&(s, e)| (e.min(end) - s.max(from)).max(0.0))
                    .sum();
                ((end - from) - busy).max(0.0)
            })
            .collect()
    }
}

impl Default for Timeline {
    fn default() -> Self {
        Self::new()
    }
}

/// The tile sums of the passes not yet added, from the first unfinished pass on.
struct Waiting {
    /// Index (in the run) of the first unfinished pass.
    first: usize,
    /// Per pass from `first`: each tile's sums once done, and how many are.
    passes: VecDeque<(Vec<Option<TileSums>>, usize)>,
    rays: u64,
}

/// What [`run_passes`] does next, asked before each piece of work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Next {
    /// Go on.
    Continue,
    /// Start no new pass, finish those started, and the run's first pass at least, so that a
    /// run always makes progress (to write a checkpoint, say).
    Drain,
    /// Start nothing more; the passes not finished are dropped (a time limit, a cancel).
    Abandon,
}

/// Renders `passes` (canonical sample ranges, in order) of every tile on all threads of the
/// current pool (of the pixels of `active` only, with a mask), adding each finished pass to
/// `acc`. `progress` is called after each tile of
/// a pass; `next(passes_added)` is asked before each piece of work (see [`Next`]). Returns
/// the number of passes added and the rays traced (for them and for any dropped work).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_passes(
    scene: &Scene,
    integrator: &Integrator,
    options: &RenderOptions,
    acc: &mut Accumulator,
    passes: &[Range<u32>],
    active: Option<&[bool]>,
    progress: &(dyn Fn() + Sync),
    next: &(dyn Fn(usize) -> Next + Sync),
    timeline: &mut Timeline,
) -> (usize, u64) {
    let spp = options.spp(scene);
    let tiles = tiles(
        scene.settings.width,
        scene.settings.height,
        options.tile_size,
    );
    let per_pass = tiles.len();
    let counter = AtomicUsize::new(0);
    // Items from here on are not started (lowered to a pass boundary by `Next::Drain`).
    let end = AtomicUsize::new(passes.len() * per_pass);
    let stopping = AtomicBool::new(false);
    let waiting = Mutex::new(Waiting {
        first: 0,
        passes: VecDeque::new(),
        rays: 0,
    });
    let advanced = Condvar::new();
    let acc = Mutex::new(acc);
    let start = timeline.start;
    let worker = || {
        let mut busy = Vec::new();
        loop {
            let added = waiting.lock().expect("no panics while held").first;
            match next(added) {
                _ if stopping.load(Ordering::Relaxed) => break,
                Next::Continue => {}
                Next::Drain => {
                    // Every item already taken lies below the next pass boundary.
                    let taken = counter.load(Ordering::SeqCst).max(1);
                    let boundary = taken.div_ceil(per_pass) * per_pass;
                    end.fetch_min(boundary, Ordering::SeqCst);
                }
                Next::Abandon => {
                    stopping.store(true, Ordering::Relaxed);
                    advanced.notify_all();
                    break;
                }
            }
            let i = counter.fetch_add(1, Ordering::SeqCst);
            if i >= end.load(Ordering::SeqCst) {
                break;
            }
            let (pass, tile) = (i / per_pass, i % per_pass);
            // At most one pass ahead of the first unfinished one.
            let mut w = waiting.lock().expect("no panics while held");
            while pass > w.first + 1 && !stopping.load(Ordering::Relaxed) {
                w = advanced.wait(w).expect("no panics while held");
            }
            drop(w);
            if stopping.load(Ordering::Relaxed) {
                break;
            }
            let t0 = start.elapsed().as_secs_f64();
            let sums = render_tile(
                scene,
                integrator,
                tiles[tile],
                passes[pass].clone(),
                spp,
                options.seed,
                options.aovs,
                active,
            );
            busy.push((t0, start.elapsed().as_secs_f64()));
            progress();
            let mut w = waiting.lock().expect("no panics while held");
            w.rays += sums.rays;
            let k = pass - w.first;
            while w.passes.len() <= k {
                w.passes.push_back((vec![None; per_pass], 0));
            }
            w.passes[k].0[tile] = Some(sums);
            w.passes[k].1 += 1;
            let mut finished = false;
            while w.passes.front().is_some_and(|p| p.1 == per_pass) {
                let (done, _) = w.passes.pop_front().expect("checked");
                let mut a = acc.lock().expect("no panics while held");
                let pass = &passes[w.first];
                for t in done.iter().flatten() {
                    a.add_in_pass(t);
                }
                a.end_pass(pass, active);
                w.first += 1;
                finished = true;
            }
            drop(w);
            if finished {
                advanced.notify_all();
            }
        }
        busy
    };
    let per_thread = rayon::broadcast(|ctx| (ctx.index(), worker()));
    for (thread, busy) in per_thread {
        timeline.record(thread, busy);
    }
    let w = waiting.into_inner().expect("no panics while held");
    (w.first, w.rays)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::test_scene::{load_str, ParseOptions};
    use crate::render::{render, Progressive, ProgressiveOptions};

    fn bits(img: &crate::film::Image) -> Vec<u32> {
        img.pixels
            .iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect()
    }

    /// Passes, tiles and threads in any combination give the same image bit for bit: the
    /// canonical passes are added in order whoever renders them.
    #[test]
    fn any_threads_and_tiles_give_the_same_bits() {
        let text = "size 24 20\ncamera 0 0 3 0 0 0 0 1 0 45\nintegrator pathtracer\n\
                    nexteventestimation mis\nspp 160\nmaxdepth 3\ndiffuse 0.7 0.6 0.5\n\
                    sphere 0 0 0 0.8\nemission 4 4 4\nsphere 0.8 1.2 0.5 0.3\n";
        let scene = load_str("t.test", text, ParseOptions::default())
            .unwrap()
            .scene;
        let run = |threads, tile_size| {
            let o = RenderOptions {
                threads: Some(threads),
                tile_size,
                ..Default::default()
            };
            let (img, stats) = render(&scene, &o, &|_, _| {}, None).unwrap();
            assert_eq!(stats.tail_idle.len(), threads);
            bits(&img)
        };
        let want = run(1, 16);
        for (threads, tile) in [(2, 16), (3, 4), (4, 7), (2, 64)] {
            assert!(
                run(threads, tile) == want,
                "{threads} threads, tiles of {tile}"
            );
        }
        // A progressive render with checkpoints due now and then drains and resumes.
        let o = RenderOptions {
            threads: Some(3),
            tile_size: 5,
            ..Default::default()
        };
        let dir = std::env::temp_dir().join(format!("penumbra-schedule-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut p = Progressive::new(&scene, &o).unwrap();
        let limits = ProgressiveOptions {
            checkpoint: Some(dir.join("c.ckpt")),
            checkpoint_every: std::time::Duration::from_nanos(1),
            ..Default::default()
        };
        p.run(&limits, &|_, _| {}, None).unwrap();
        assert!(bits(&p.image()) == want, "progressive with checkpoints");
        assert!(p.checkpoints_written() >= 1);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn tail_idle_counts_the_time_without_work_at_the_end() {
        let mut t = Timeline::new();
        t.record(0, vec![(0.0, 5.0), (5.0, 10.0)]);
        t.record(1, vec![(0.0, 9.0)]);
        t.record(3, vec![(0.0, 4.0), (9.8, 10.0)]);
        let idle = t.tail_idle(0.1);
        assert_eq!(idle.len(), 4);
        let want = [0.0, 1.0, 1.0, 0.8];
        for (got, want) in idle.iter().zip(want) {
            assert!((got - want).abs() < 1e-9, "{idle:?}");
        }
    }
}
