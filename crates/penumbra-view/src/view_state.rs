//! The render thread's view of what to render and show: the camera, the page's controls,
//! the display settings, and the last frame and whole-pass accumulation. Commands from the
//! pages change it ([`ViewState::apply`]); the render loop reads it.

use crate::backend::Work;
use crate::controls::{Channel, Controls};
use crate::frames;
use crate::hub::Hub;
use crate::protocol::{Command, Notice, Status};
use crate::save::SaveTarget;
use crate::view_camera::{Projection, ViewCamera};
use penumbra::aov::AovImage;
use penumbra::camera::Camera;
use penumbra::denoise::Denoiser;
use penumbra::film::{Image, ImageFormat};
use penumbra::math::{Ray, Vec2};
use penumbra::render::RenderOptions;
use penumbra::scene::{IntegratorKind, Scene};
use std::time::Instant;

/// A frame as rendered: its beauty and AOVs, the denoised beauty where denoising, its
/// samples per pixel and stage.
pub(crate) struct Shown {
    pub image: AovImage,
    pub denoised: Option<Image>,
    pub spp: u32,
    pub stage: &'static str,
}

/// The last whole-pass accumulation of a generation, with the controls it was rendered
/// under (what a save writes).
pub(crate) struct Saved {
    pub image: AovImage,
    pub spp: u32,
    pub controls: Controls,
}

/// The view a render is made of, and the display settings.
pub(crate) struct ViewState {
    /// The scene's own camera, exact (what `penumbra render` of the file uses).
    pub home_camera: Camera,
    /// Its parameters.
    pub home: ViewCamera,
    /// The camera the pages chose.
    pub view: ViewCamera,
    /// The integrator and spp of the scene (or the command line), when the page has not
    /// chosen.
    pub file_integrator: IntegratorKind,
    pub file_spp: u32,
    /// The page's integrator, spp, channel and denoising.
    pub controls: Controls,
    pub exposure: f32,
    pub gamma: f32,
    pub paused: bool,
    pub full: (u32, u32),
    pub generation: u32,
    pub started: Instant,
    pub work: Work,
    /// The device rendering, for the pages.
    pub device: String,
    pub saved: Option<Saved>,
    /// The last frame shown, re-sent when the display changes.
    pub shown: Option<Shown>,
    /// Where saves go, in words.
    pub save_to: String,
    /// The denoiser, or why there is none.
    pub denoiser: Result<Denoiser, String>,
    /// Files watched, and why none are where none are.
    pub watched: usize,
    pub unwatched: Option<String>,
}

/// What a command asks of the render loop.
pub(crate) enum Effect {
    /// Start over with the new view.
    Restart,
    /// Nothing for the render.
    Continue,
}

impl ViewState {
    /// The state of a render of `scene` just loaded.
    pub fn new(
        scene: &Scene,
        options: &RenderOptions,
        save: &SaveTarget,
        denoiser: Result<Denoiser, String>,
    ) -> ViewState {
        let home = ViewCamera::of_scene(scene);
        ViewState {
            home_camera: scene.camera,
            home,
            view: home,
            file_integrator: scene.settings.integrator,
            file_spp: options.spp(scene),
            controls: Controls::default(),
            exposure: 0.0,
            gamma: scene.settings.gamma,
            paused: false,
            full: (scene.settings.width, scene.settings.height),
            generation: 0,
            started: Instant::now(),
            work: Work::default(),
            device: String::new(),
            saved: None,
            shown: None,
            save_to: save.describe(),
            denoiser,
            watched: 0,
            unwatched: None,
        }
    }

    /// The integrator to render with.
    pub fn integrator(&self) -> IntegratorKind {
        self.controls.integrator.unwrap_or(self.file_integrator)
    }

    /// The samples per pixel to render.
    pub fn spp(&self) -> u32 {
        self.controls.spp.unwrap_or(self.file_spp)
    }

    /// The render's options for this state: its spp and the AOVs the controls need.
    pub fn render_options(&self, options: &RenderOptions) -> RenderOptions {
        RenderOptions {
            spp: Some(self.spp()),
            aovs: self.controls.aovs(),
            ..options.clone()
        }
    }

    /// Takes a reloaded scene: its camera, size, integrator and spp (those the page chose
    /// stay); the view stays where the pages put it unless it was the file's camera (then it
    /// is the new file's camera).
    pub fn take_scene(&mut self, scene: &Scene, options: &RenderOptions) {
        let was_home = self.view == self.home;
        self.home_camera = scene.camera;
        self.home = ViewCamera::of_scene(scene);
        self.full = (scene.settings.width, scene.settings.height);
        self.file_integrator = scene.settings.integrator;
        self.file_spp = options.spp(scene);
        self.gamma = scene.settings.gamma;
        if was_home || self.view.camera(self.full.0, self.full.1).is_err() {
            self.view = self.home;
        }
    }

    /// The camera for a `w x h` image: the scene's own at full size while the view is home.
    pub fn camera(&self, w: u32, h: u32) -> Result<Camera, penumbra::camera::CameraError> {
        match self.view == self.home && (w, h) == self.full {
            true => Ok(self.home_camera),
            false => self.view.camera(w, h),
        }
    }

    /// The status of a frame of `width x height` at `spp`, as JSON.
    pub fn status(&self, width: u32, height: u32, spp: u32, stage: &'static str) -> String {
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
            saved_spp: self.saved.as_ref().map_or(0, |s| s.spp),
            target_spp: self.spp(),
            elapsed,
            mrays: self.work.rays as f64 / elapsed.max(1e-9) / 1e6,
            msamples: self.work.samples as f64 / elapsed.max(1e-9) / 1e6,
            device: self.device.clone(),
            camera: self.view,
            camera_text: self.view.test_lines(),
            home: self.view == self.home,
            exposure: self.exposure,
            gamma: self.gamma,
            save_to: self.save_to.clone(),
            integrator: self.integrator().name(),
            integrators: Controls::integrator_names(),
            channel: self.controls.channel,
            denoise: self.controls.denoise,
            denoise_unavailable: self.denoiser.as_ref().err().cloned(),
            watched: self.watched,
            unwatched: self.unwatched.clone(),
        };
        serde_json::to_string(&status).expect("a status serialises")
    }

    /// Applies a command (the scene is read for focusing and the gamma of saves).
    pub fn apply(&mut self, scene: &Scene, save: &SaveTarget, hub: &Hub, c: Command) -> Effect {
        if let Err(e) = c.check(self.denoiser.as_ref().err().map(String::as_str)) {
            // The server checks too; this keeps the render's state valid whoever sends.
            hub.notify(Notice::json("error", &e));
            return Effect::Continue;
        }
        match c {
            Command::Camera { camera } if camera == self.view => Effect::Continue,
            Command::Camera { camera } => match camera.camera(self.full.0, self.full.1) {
                Ok(_) => {
                    self.view = camera;
                    Effect::Restart
                }
                Err(e) => {
                    hub.notify(Notice::json("error", &format!("camera refused: {e}")));
                    Effect::Continue
                }
            },
            Command::Reset => {
                self.view = self.home;
                Effect::Restart
            }
            Command::Focus { x, y } => match self.focus_distance(scene, x, y) {
                Some(d) => match &mut self.view.projection {
                    Projection::Perspective { focus, .. } if *focus != d => {
                        *focus = d;
                        Effect::Restart
                    }
                    // An orthographic view has no lens: nothing changes, nothing restarts.
                    _ => Effect::Continue,
                },
                None => {
                    hub.notify(Notice::json("error", "nothing there to focus on"));
                    Effect::Continue
                }
            },
            Command::Display { exposure, gamma } => {
                if exposure.is_finite() && gamma.is_finite() && gamma > 0.0 {
                    self.exposure = exposure.clamp(-20.0, 20.0);
                    self.gamma = gamma.clamp(0.1, 10.0);
                    self.republish(hub);
                }
                Effect::Continue
            }
            Command::Pause { paused } => {
                self.paused = paused;
                self.republish(hub);
                Effect::Continue
            }
            Command::Save { format } => {
                let format = match format.as_str() {
                    "exr" => ImageFormat::Exr,
                    _ => ImageFormat::Png,
                };
                let notice = match &self.saved {
                    None => {
                        Notice::json("error", "nothing to save yet: the first pass is not done")
                    }
                    Some(saved) => {
                        let gamma = scene.settings.gamma;
                        let denoiser = self.denoiser.as_ref().ok();
                        match frames::save(save, saved, format, gamma, denoiser) {
                            Ok(path) => Notice::json(
                                "saved",
                                &format!("saved {} spp to {}", saved.spp, path.display()),
                            ),
                            Err(e) => Notice::json("error", &e.to_string()),
                        }
                    }
                };
                hub.notify(notice);
                Effect::Continue
            }
            Command::Integrator { name } => {
                let kind = Controls::integrator_named(&name).expect("checked above");
                self.choose(|c| c.integrator = Some(kind))
            }
            Command::Spp { spp } => {
                let spp = Controls::checked_spp(spp).expect("checked above");
                self.choose(|c| c.spp = Some(spp))
            }
            Command::Channel { channel } => self.choose(|c| c.channel = channel),
            Command::Denoise { on } => self.choose(|c| c.denoise = on),
        }
    }

    /// Changes the controls; a restart where that changes what is rendered (choosing the
    /// file's own integrator or spp records the choice, so that it outlives a reload, but
    /// renders the same).
    fn choose(&mut self, change: impl FnOnce(&mut Controls)) -> Effect {
        let before = self.rendered();
        change(&mut self.controls);
        match self.rendered() == before {
            true => Effect::Continue,
            false => Effect::Restart,
        }
    }

    /// What the controls make of the render: integrator, spp, channel and denoising.
    fn rendered(&self) -> (IntegratorKind, u32, Channel, bool) {
        let c = self.controls;
        (self.integrator(), self.spp(), c.channel, c.denoise)
    }

    /// Publishes the last frame again (after a display change).
    fn republish(&mut self, hub: &Hub) {
        if let Some(shown) = self.shown.take() {
            frames::publish(self, hub, shown);
        }
    }

    /// The distance along the view of the first surface under image point (x, y).
    fn focus_distance(&self, scene: &Scene, x: f64, y: f64) -> Option<f32> {
        if !(0.0..=1.0).contains(&x) || !(0.0..=1.0).contains(&y) {
            return None;
        }
        let (w, h) = self.full;
        let camera = self.view.camera(w, h).ok()?;
        let centre = Vec2::splat(0.5);
        let ray: Ray = camera.ray((x * w as f64) as f32, (y * h as f64) as f32, centre);
        let hit = scene.intersect(&ray)?;
        let [_, _, back] = camera.frame();
        let d = hit.t * ray.dir.dot(-back);
        (d.is_finite() && d > 0.0).then_some(d)
    }
}
