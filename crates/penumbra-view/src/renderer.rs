//! The render thread: it owns the scene and renders, for the camera the pages last sent,
//! first small previews of one sample per pixel (so that a moved camera shows at once), then
//! the scene's canonical 16-sample passes at full size, publishing a frame after each. Every
//! command that changes the view cancels the render in flight (between tiles) and starts
//! again from the smallest preview.

use crate::hub::Hub;
use crate::protocol::{frame_message, Command, Notice, Status};
use crate::save::SaveTarget;
use crate::view_camera::{Projection, ViewCamera};
use crate::watch::{Reload, Watcher};
use penumbra::camera::Camera;
use penumbra::error::Error;
use penumbra::film::{Image, ImageFormat};
use penumbra::math::{Ray, Vec2};
use penumbra::render::{render, Progressive, RenderOptions};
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

/// The view a render is made of, and the display settings.
struct ViewState {
    /// The scene's own camera, exact (what `penumbra render` of the file uses).
    home_camera: Camera,
    /// Its parameters.
    home: ViewCamera,
    /// The camera the pages chose.
    view: ViewCamera,
    exposure: f32,
    gamma: f32,
    paused: bool,
    full: (u32, u32),
    target_spp: u32,
    generation: u32,
    started: Instant,
    rays: u64,
    /// The last whole-pass accumulation of this generation and its samples per pixel.
    saved: Option<(Image, u32)>,
    /// The last frame shown (its image, samples and stage), re-sent when the display changes.
    shown: Option<(Image, u32, &'static str)>,
    /// Where saves go, in words.
    save_to: String,
}

/// What a command asks of the render loop.
enum Effect {
    /// Start over with the new view.
    Restart,
    /// Nothing for the render.
    Continue,
}

/// Runs the render loop until `control.stop` is set or the command channel closes; without
/// `previews` every restart goes straight to the full passes (the naive viewer, for
/// comparison).
pub fn run(
    mut scene: Scene,
    options: RenderOptions,
    previews: bool,
    save: SaveTarget,
    hub: &Hub,
    control: Control,
    reload: Option<Reload>,
) {
    let mut watcher = reload.map(Watcher::new);
    let mut reloaded: Option<Scene> = None;
    let home = ViewCamera::of_scene(&scene);
    let full = (scene.settings.width, scene.settings.height);
    let mut state = ViewState {
        home_camera: scene.camera,
        home,
        view: home,
        exposure: 0.0,
        gamma: scene.settings.gamma,
        paused: false,
        full,
        target_spp: options.spp(&scene),
        generation: 0,
        started: Instant::now(),
        rays: 0,
        saved: None,
        shown: None,
        save_to: save.describe(),
    };
    let stopped = || control.stop.load(Ordering::Relaxed);
    'generation: while !stopped() {
        control.cancel.store(false, Ordering::SeqCst);
        if let Some(s) = reloaded.take() {
            scene = s;
            state.take_scene(&scene, &options);
            hub.notify(Notice::json("saved", "scene reloaded"));
        }
        let full = state.full;
        // Commands that came while the last render ran: the latest view wins.
        loop {
            match control.commands.try_recv() {
                Ok(c) => {
                    apply(&mut state, &scene, &save, hub, c);
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => return,
            }
        }
        state.generation += 1;
        state.started = Instant::now();
        state.rays = 0;
        state.saved = None;
        let stages = if previews { &PREVIEWS[..] } else { &[] };
        for &(divisor, spp) in stages {
            reloaded = reload_if_changed(&mut watcher, hub);
            if reloaded.is_some() {
                continue 'generation;
            }
            let (w, h) = ((full.0 / divisor).max(1), (full.1 / divisor).max(1));
            let camera = match state.camera(w, h) {
                Ok(c) => c,
                Err(e) => {
                    hub.notify(Notice::json("error", &format!("camera: {e}")));
                    if state.view == state.home {
                        // The file's own view fails too: nothing to fall back to.
                        break 'generation;
                    }
                    state.view = state.home;
                    continue 'generation;
                }
            };
            scene.set_view(camera, w, h);
            let preview = RenderOptions {
                spp: Some(spp),
                ..options.clone()
            };
            match render(&scene, &preview, &|_, _| {}, Some(&control.cancel)) {
                Ok((image, stats)) => {
                    state.rays += stats.rays;
                    publish(&mut state, hub, image, spp, "preview");
                }
                Err(Error::Cancelled) => continue 'generation,
                Err(e) => {
                    hub.notify(Notice::json("error", &e.to_string()));
                    break 'generation;
                }
            }
        }
        let camera = state
            .camera(full.0, full.1)
            .expect("checked by the previews");
        scene.set_view(camera, full.0, full.1);
        let mut progressive = match Progressive::new(&scene, &options) {
            Ok(p) => p,
            Err(e) => {
                hub.notify(Notice::json("error", &e.to_string()));
                break;
            }
        };
        let mut rays_before = 0;
        loop {
            // Between passes: the commands that do not restart are handled here.
            let wait = match progressive.is_complete() || state.paused {
                true => Some(Duration::from_millis(100)),
                false => None,
            };
            if let Some(c) = next_command(&control.commands, wait) {
                let Some(c) = c else { return };
                match apply(&mut state, &scene, &save, hub, c) {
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
            if progressive.is_complete() || state.paused {
                continue;
            }
            match progressive.run_next_pass(Some(&control.cancel)) {
                Ok(true) => {
                    let rays = progressive.stats().rays;
                    state.rays += rays - rays_before;
                    rays_before = rays;
                    let spp = progressive.samples_done();
                    let image = progressive.image();
                    state.saved = Some((image.clone(), spp));
                    let stage = match progressive.is_complete() {
                        true => "complete",
                        false => "passes",
                    };
                    publish(&mut state, hub, image, spp, stage);
                }
                Ok(false) => continue 'generation,
                Err(e) => {
                    hub.notify(Notice::json("error", &e.to_string()));
                    break 'generation;
                }
            }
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

impl ViewState {
    /// Takes a reloaded scene: its camera, size and spp; the view stays where the pages put
    /// it unless it was the file's camera (then it is the new file's camera).
    fn take_scene(&mut self, scene: &Scene, options: &RenderOptions) {
        let was_home = self.view == self.home;
        self.home_camera = scene.camera;
        self.home = ViewCamera::of_scene(scene);
        self.full = (scene.settings.width, scene.settings.height);
        self.target_spp = options.spp(scene);
        self.gamma = scene.settings.gamma;
        if was_home || self.view.camera(self.full.0, self.full.1).is_err() {
            self.view = self.home;
        }
    }

    /// The camera for a `w x h` image: the scene's own at full size while the view is home.
    fn camera(&self, w: u32, h: u32) -> Result<Camera, penumbra::camera::CameraError> {
        match self.view == self.home && (w, h) == self.full {
            true => Ok(self.home_camera),
            false => self.view.camera(w, h),
        }
    }

    fn status(&self, width: u32, height: u32, spp: u32, stage: &'static str, save: &str) -> String {
        let elapsed = self.started.elapsed().as_secs_f64();
        let status = Status {
            kind: "status",
            generation: self.generation,
            stage: if self.paused && stage != "complete" {
                "paused"
            } else {
                stage
            },
            width,
            height,
            full_width: self.full.0,
            full_height: self.full.1,
            spp,
            saved_spp: self.saved.as_ref().map_or(0, |s| s.1),
            target_spp: self.target_spp,
            elapsed,
            mrays: self.rays as f64 / elapsed.max(1e-9) / 1e6,
            camera: self.view,
            camera_text: self.view.test_lines(),
            home: self.view == self.home,
            exposure: self.exposure,
            gamma: self.gamma,
            save_to: save.to_string(),
        };
        serde_json::to_string(&status).expect("a status serialises")
    }
}

/// Applies a command to the view (the scene is read for focusing only).
fn apply(state: &mut ViewState, scene: &Scene, save: &SaveTarget, hub: &Hub, c: Command) -> Effect {
    match c {
        Command::Camera { camera } => match camera.camera(state.full.0, state.full.1) {
            Ok(_) => {
                state.view = camera;
                Effect::Restart
            }
            Err(e) => {
                hub.notify(Notice::json("error", &format!("camera refused: {e}")));
                Effect::Continue
            }
        },
        Command::Reset => {
            state.view = state.home;
            Effect::Restart
        }
        Command::Focus { x, y } => match focus_distance(state, scene, x, y) {
            Some(d) => {
                if let Projection::Perspective { focus, .. } = &mut state.view.projection {
                    *focus = d;
                }
                Effect::Restart
            }
            None => {
                hub.notify(Notice::json("error", "nothing there to focus on"));
                Effect::Continue
            }
        },
        Command::Display { exposure, gamma } => {
            if exposure.is_finite() && gamma.is_finite() && gamma > 0.0 {
                state.exposure = exposure.clamp(-20.0, 20.0);
                state.gamma = gamma.clamp(0.1, 10.0);
                if let Some((image, spp, stage)) = state.shown.take() {
                    publish(state, hub, image, spp, stage);
                }
            }
            Effect::Continue
        }
        Command::Pause { paused } => {
            state.paused = paused;
            if let Some((image, spp, stage)) = state.shown.take() {
                publish(state, hub, image, spp, stage);
            }
            Effect::Continue
        }
        Command::Save { format } => {
            let format = match format.as_str() {
                "exr" => ImageFormat::Exr,
                _ => ImageFormat::Png,
            };
            let notice = match &state.saved {
                None => Notice::json("error", "nothing to save yet: the first pass is not done"),
                Some((image, spp)) => match save.write(image, *spp, format, scene.settings.gamma) {
                    Ok(path) => {
                        Notice::json("saved", &format!("saved {spp} spp to {}", path.display()))
                    }
                    Err(e) => Notice::json("error", &e.to_string()),
                },
            };
            hub.notify(notice);
            Effect::Continue
        }
    }
}

/// The distance along the view of the first surface under image point (x, y), for focusing.
fn focus_distance(state: &ViewState, scene: &Scene, x: f64, y: f64) -> Option<f32> {
    if !(0.0..=1.0).contains(&x) || !(0.0..=1.0).contains(&y) {
        return None;
    }
    let (w, h) = state.full;
    let camera = state.view.camera(w, h).ok()?;
    let centre = Vec2::splat(0.5);
    let ray: Ray = camera.ray((x * w as f64) as f32, (y * h as f64) as f32, centre);
    let hit = scene.intersect(&ray)?;
    let [_, _, back] = camera.frame();
    let d = hit.t * ray.dir.dot(-back);
    (d.is_finite() && d > 0.0).then_some(d)
}

/// Publishes `image` (tone-mapped for display) with its status.
fn publish(state: &mut ViewState, hub: &Hub, image: Image, spp: u32, stage: &'static str) {
    let scale = 2f32.powf(state.exposure);
    let rgb = match scale == 1.0 {
        true => image.to_rgb8(state.gamma),
        false => {
            let mut scaled = image.clone();
            scaled.pixels.iter_mut().for_each(|p| *p *= scale);
            scaled.to_rgb8(state.gamma)
        }
    };
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|c| [c[0], c[1], c[2], 255])
        .collect();
    let (w, h) = (image.width, image.height);
    let frame = frame_message(w, h, state.generation, spp, &rgba);
    let status = state.status(w, h, spp, stage, &state.save_to.clone());
    hub.publish(status, Some(frame));
    state.shown = Some((image, spp, stage));
}
