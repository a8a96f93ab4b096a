//! The render thread: it owns the scene and renders (on the CPU or a GPU, `backend.rs`), for
//! the camera the pages last sent, first small previews of one sample per pixel (so that a
//! moved camera shows at once), then passes of 16 samples per pixel at full size, publishing
//! a frame after each. Every
//! command that may change the view cancels the render in flight (between tiles); if it
//! does change it (camera, integrator, spp, channel, denoising), the render starts again
//! from the smallest preview, otherwise the accumulation goes on from its last whole pass.

use crate::backend::{Backend, Failed, ViewDevice, Work};
use crate::frames::{publish, shown};
use crate::hub::Hub;
use crate::protocol::{Command, Notice};
use crate::save::SaveTarget;
use crate::view_state::{Effect, Saved, ViewState};
use crate::watch::{Reload, Watcher};
use penumbra::denoise::Denoiser;
use penumbra::render::RenderOptions;
use penumbra::scene::Scene;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The previews before the full passes: image size divisor and samples per pixel. A quarter
/// size frame at one sample costs a sixteenth of a full one-sample frame, which costs a
/// sixteenth of a pass.
const PREVIEWS: [(u32, u32); 2] = [(4, 1), (1, 1)];

/// How the render thread is reached.
pub struct Control {
    /// Commands from the pages, in order.
    pub commands: Receiver<Command>,
    /// Set by a page that sent a restarting command, to stop the render in flight.
    pub cancel: Arc<AtomicBool>,
    /// Set to stop the thread.
    pub stop: Arc<AtomicBool>,
}

/// What the render thread is given besides the scene.
pub struct Setup {
    /// Threads, seed and the spp of the command line.
    pub options: RenderOptions,
    /// Small previews after each change (off: the naive full-size restart).
    pub previews: bool,
    /// Where saves go.
    pub save: SaveTarget,
    /// The denoiser, or why there is none.
    pub denoiser: Result<Denoiser, String>,
    /// How to reload the scene when its files change (`None`: nothing to watch).
    pub reload: Option<Reload>,
    /// Why nothing is watched, shown on the page (a scene built in code).
    pub unwatched: Option<String>,
    /// The CPU or a GPU.
    pub device: ViewDevice,
}

/// Runs the render loop until `control.stop` is set or the command channel closes; without
/// `setup.previews` every restart goes straight to the full passes (the naive viewer, for
/// comparison). An error is shown on the pages, and the loop waits for a command that
/// changes the render or for an edit of the scene's files.
pub fn run(mut scene: Scene, setup: Setup, hub: &Hub, control: Control) {
    let Setup {
        options,
        previews,
        save,
        denoiser,
        reload,
        unwatched,
        device,
    } = setup;
    let mut backend = Backend::new(device);
    let mut watcher = reload.map(Watcher::new);
    let mut reloaded: Option<Scene> = None;
    let mut state = ViewState::new(&scene, &options, &save, denoiser);
    state.unwatched = unwatched;
    state.device = backend.name();
    let stopped = || control.stop.load(Ordering::Relaxed);
    // After an error: a restart of the loop `$generation` (labels are hygienic), or the end
    // of the thread.
    macro_rules! failed {
        ($generation:lifetime, $message:expr) => {{
            hub.notify(Notice::json("error", &$message));
            let waited = Waiting {
                control: &control,
                scene: &scene,
                save: &save,
                hub,
            };
            match waited.for_change(&mut state, &mut watcher, &mut reloaded) {
                true => continue $generation,
                false => return,
            }
        }};
    }
    'generation: while !stopped() {
        control.cancel.store(false, Ordering::SeqCst);
        if let Some(s) = reloaded.take() {
            scene = s;
            state.take_scene(&scene, &options);
            backend.scene_changed();
            hub.notify(Notice::json("saved", "scene reloaded"));
        }
        state.watched = watcher.as_ref().map_or(0, Watcher::watched);
        let full = state.full;
        // Commands that came while the last render ran: the latest view wins.
        if take_commands(&control, &mut state, &scene, &save, hub).is_none() {
            return;
        }
        state.generation += 1;
        state.started = Instant::now();
        state.work = Work::default();
        state.saved = None;
        scene.settings.integrator = state.integrator();
        let render_options = state.render_options(&options);
        let controls = state.controls;
        let stages = if previews { &PREVIEWS[..] } else { &[] };
        let mut stage = 0;
        while let Some(&(divisor, spp)) = stages.get(stage) {
            reloaded = reload_if_changed(&mut watcher, hub);
            if reloaded.is_some() {
                continue 'generation;
            }
            let (w, h) = ((full.0 / divisor).max(1), (full.1 / divisor).max(1));
            let camera = match state.camera(w, h) {
                Ok(c) => c,
                Err(e) if state.view == state.home => {
                    // The file's own view fails too: nothing to fall back to.
                    failed!('generation, format!("camera: {e}"))
                }
                Err(e) => {
                    hub.notify(Notice::json("error", &format!("camera: {e}")));
                    state.view = state.home;
                    continue 'generation;
                }
            };
            scene.set_view(camera, w, h);
            let preview = RenderOptions {
                spp: Some(spp),
                ..render_options.clone()
            };
            match backend.preview(&scene, &preview, &control.cancel) {
                Ok((image, work)) => {
                    state.work.add(work);
                    let frame = shown(&state, hub, image, spp, "preview");
                    publish(&mut state, hub, frame);
                    stage += 1;
                }
                // A page sends its command before it cancels, so the commands waiting say
                // whether to start again; with none that do (the command was taken already,
                // or changes nothing) this preview is rendered again.
                Err(Failed::Cancelled) => {
                    control.cancel.store(false, Ordering::SeqCst);
                    if stopped() {
                        return;
                    }
                    match take_commands(&control, &mut state, &scene, &save, hub) {
                        None => return,
                        Some(true) => continue 'generation,
                        Some(false) => {}
                    }
                }
                Err(Failed::Error(e)) => failed!('generation, e),
            }
        }
        let camera = match state.camera(full.0, full.1) {
            Ok(c) => c,
            Err(e) => failed!('generation, format!("camera: {e}")),
        };
        scene.set_view(camera, full.0, full.1);
        let mut accumulation = match backend.accumulation(&scene, &render_options) {
            Ok(a) => a,
            Err(Failed::Error(e)) => failed!('generation, e),
            Err(Failed::Cancelled) => continue 'generation,
        };
        let mut work_before = Work::default();
        loop {
            // Between passes: every command is taken here; those that change the render
            // start it again, the others (and those that change nothing) leave it going.
            let wait = match accumulation.is_complete() || state.paused {
                true => Some(Duration::from_millis(100)),
                false => None,
            };
            if let Some(c) = next_command(&control.commands, wait) {
                let Some(c) = c else { return };
                match state.apply(&scene, &save, hub, c) {
                    Effect::Restart => continue 'generation,
                    Effect::Continue => continue,
                }
            }
            if stopped() {
                return;
            }
            reloaded = reload_if_changed(&mut watcher, hub);
            if reloaded.is_some() {
                continue 'generation;
            }
            if accumulation.is_complete() || state.paused {
                continue;
            }
            match accumulation.run_next_pass(&control.cancel) {
                Ok(true) => {
                    let work = accumulation.work();
                    state.work.add(work.since(work_before));
                    work_before = work;
                    let spp = accumulation.samples_done();
                    let image = match accumulation.aov_image() {
                        Ok(image) => image,
                        Err(Failed::Error(e)) => failed!('generation, e),
                        Err(Failed::Cancelled) => continue,
                    };
                    state.saved = Some(Saved {
                        image: image.clone(),
                        spp,
                        controls,
                    });
                    let stage = match accumulation.is_complete() {
                        true => "complete",
                        false => "passes",
                    };
                    let frame = shown(&state, hub, image, spp, stage);
                    publish(&mut state, hub, frame);
                }
                // Cancelled by a page: the pass in flight is dropped (the accumulation keeps
                // the passes before it) and the commands decide whether to start again.
                Ok(false) => control.cancel.store(false, Ordering::SeqCst),
                Err(Failed::Error(e)) => failed!('generation, e),
                Err(Failed::Cancelled) => control.cancel.store(false, Ordering::SeqCst),
            }
        }
    }
}

/// What the render thread waits with after an error.
struct Waiting<'a> {
    control: &'a Control,
    scene: &'a Scene,
    save: &'a SaveTarget,
    hub: &'a Hub,
}

impl Waiting<'_> {
    /// After an error shown on the pages: waits for a command that changes the render, or
    /// for the scene's files to change and load (into `reloaded`). `true`: start again;
    /// `false`: stop the thread.
    fn for_change(
        &self,
        state: &mut ViewState,
        watcher: &mut Option<Watcher>,
        reloaded: &mut Option<Scene>,
    ) -> bool {
        let control = self.control;
        control.cancel.store(false, Ordering::SeqCst);
        loop {
            if control.stop.load(Ordering::Relaxed) {
                return false;
            }
            match next_command(&control.commands, Some(Duration::from_millis(100))) {
                Some(None) => return false,
                Some(Some(c)) => {
                    if let Effect::Restart = state.apply(self.scene, self.save, self.hub, c) {
                        return true;
                    }
                }
                None => {}
            }
            *reloaded = reload_if_changed(watcher, self.hub);
            if reloaded.is_some() {
                return true;
            }
        }
    }
}

/// Applies every command waiting: whether one changes the render (`None`: the channel is
/// closed).
fn take_commands(
    control: &Control,
    state: &mut ViewState,
    scene: &Scene,
    save: &SaveTarget,
    hub: &Hub,
) -> Option<bool> {
    let mut restart = false;
    loop {
        match control.commands.try_recv() {
            Ok(c) => restart |= matches!(state.apply(scene, save, hub, c), Effect::Restart),
            Err(TryRecvError::Empty) => return Some(restart),
            Err(TryRecvError::Disconnected) => return None,
        }
    }
}

/// The scene again if one of its files changed and it loads; a load that fails is shown on
/// the pages, and the render goes on with the scene it has.
fn reload_if_changed(watcher: &mut Option<Watcher>, hub: &Hub) -> Option<Scene> {
    let w = watcher.as_mut()?;
    if !w.changed() {
        return None;
    }
    match w.load() {
        Ok(s) => Some(s),
        Err(e) => {
            hub.notify(Notice::json("error", &e));
            None
        }
    }
}

/// The next command: none waiting (or, with `wait`, none within it) is `None`; a closed
/// channel is `Some(None)`.
fn next_command(commands: &Receiver<Command>, wait: Option<Duration>) -> Option<Option<Command>> {
    let got = match wait {
        None => commands.try_recv().map_err(|e| match e {
            TryRecvError::Empty => RecvTimeoutError::Timeout,
            TryRecvError::Disconnected => RecvTimeoutError::Disconnected,
        }),
        Some(w) => commands.recv_timeout(w),
    };
    match got {
        Ok(c) => Some(Some(c)),
        Err(RecvTimeoutError::Timeout) => None,
        Err(RecvTimeoutError::Disconnected) => Some(None),
    }
}
