//! `Camera`, `Film`, `Sampler`, `Integrator` and `PixelFilter`: kept as read, then put into
//! the builder once the scene is read (the camera decides whether the world is mirrored when
//! `WorldBegin` comes).

use super::params::{ParamType, Params};
use super::{Fail, Reader, MAX_RESOLUTION};
use crate::camera::{ScreenWindow, ThinLens};
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::sampling::{PixelFilter, SamplerKind};
use crate::scene::{ImportanceSampling, IntegratorKind, LightSelection, NextEventEstimation};
use glam::{DMat4, DVec3, DVec4};
use std::path::Path;

/// The reflection x -> -x that turns pbrt's left-handed camera into a right-handed one.
pub(super) const MIRROR: DMat4 = DMat4::from_cols(
    DVec4::new(-1.0, 0.0, 0.0, 0.0),
    DVec4::Y,
    DVec4::Z,
    DVec4::W,
);

/// The camera as given: its kind and field of view, lens, and pbrt's camera-from-world.
#[derive(Clone, Debug)]
pub(super) struct CameraSpec {
    camera_from_world: DMat4,
    /// Perspective field of view on the image's shorter axis, degrees; `None`: orthographic.
    fov: Option<f64>,
    /// The `screenwindow` (x min, x max, y min, y max), if given: in units of tan(fov / 2)
    /// for a perspective camera, of camera space for an orthographic one.
    screen_window: Option<[f64; 4]>,
    /// The `frameaspectratio`, if given.
    frame_aspect: Option<f64>,
    /// A perspective camera's thin lens.
    lens: Option<ThinLens>,
    line: usize,
}

/// What the statements before `WorldBegin` set.
#[derive(Clone, Debug)]
pub(super) struct Options {
    camera: Option<CameraSpec>,
    resolution: (u32, u32),
    output: Option<String>,
    spp: u32,
    sampler: SamplerKind,
    max_depth: i32,
    light_selection: LightSelection,
    filter: PixelFilter,
}

impl Default for Options {
    /// pbrt-v4's defaults: a 1280 x 720 film, 16 samples, `maxdepth 5`, a Gaussian filter of
    /// radius 1.5 and sigma 0.5, the light BVH.
    fn default() -> Self {
        Options {
            camera: None,
            resolution: (1280, 720),
            output: None,
            spp: 16,
            sampler: SamplerKind::Sobol,
            max_depth: 5,
            light_selection: LightSelection::Bvh,
            filter: PixelFilter::Gaussian {
                radius: 1.5,
                sigma: 0.5,
            },
        }
    }
}

impl Reader {
    /// `Camera`, `Film`, `Sampler`, `Integrator` or `PixelFilter` of type `kind`.
    pub(super) fn option_statement(
        &mut self,
        statement: &str,
        kind: &str,
        params: &Params,
        line: usize,
    ) -> std::result::Result<(), Fail> {
        if self.in_world {
            return Err(Fail::at(
                line,
                format!("{statement} must come before WorldBegin"),
            ));
        }
        match statement {
            "Camera" => self.camera(kind, params, line),
            "Film" => self.film(kind, params, line),
            "Sampler" => {
                let spp = params.int("pixelsamples", 16)?;
                let (spp, sampler) = match kind {
                    "stratified" => {
                        let (x, y) = (params.int("xsamples", 4)?, params.int("ysamples", 4)?);
                        params.bool("jitter", true)?;
                        (x.saturating_mul(y), SamplerKind::Stratified)
                    }
                    "zsobol" | "sobol" | "paddedsobol" | "halton" | "pmj02bn" | "independent" => {
                        params.string("randomization", ParamType::String)?;
                        params.int("seed", 0)?;
                        (spp, SamplerKind::Sobol)
                    }
                    other => {
                        return Err(Fail::at(line, format!("unknown sampler \"{other}\"")));
                    }
                };
                if !(1..=1 << 24).contains(&spp) {
                    return Err(Fail::at(
                        line,
                        format!("{spp} samples per pixel: give 1 to {}", 1 << 24),
                    ));
                }
                if !matches!(kind, "zsobol" | "sobol" | "paddedsobol" | "stratified") {
                    self.note_once(
                        "sampler",
                        line,
                        format!("Sampler \"{kind}\": drawn as Owen-scrambled Sobol points"),
                    );
                }
                self.options.spp = spp as u32;
                self.options.sampler = sampler;
                Ok(())
            }
            "Integrator" => {
                let depth = params.int("maxdepth", 5)?;
                if !(0..=crate::format::test_scene::MAX_DEPTH as i64).contains(&depth) {
                    return Err(Fail::at(
                        line,
                        format!(
                            "maxdepth {depth}: give 0 to {}",
                            crate::format::test_scene::MAX_DEPTH
                        ),
                    ));
                }
                self.options.max_depth = depth as i32;
                params.bool("regularize", false)?;
                match params.string("lightsampler", ParamType::String)? {
                    None | Some("bvh") => self.options.light_selection = LightSelection::Bvh,
                    Some("power") => self.options.light_selection = LightSelection::Power,
                    Some(other) => {
                        self.options.light_selection = LightSelection::Power;
                        self.warn(
                            line,
                            format!("lightsampler \"{other}\": lights are chosen by power"),
                        );
                    }
                }
                if !matches!(kind, "volpath" | "path") {
                    self.warn(
                        line,
                        format!(
                            "Integrator \"{kind}\": rendered by penumbra's path tracer, the \
                             nearest it has"
                        ),
                    );
                }
                Ok(())
            }
            _ => self.pixel_filter(kind, params, line),
        }
    }

    fn camera(
        &mut self,
        kind: &str,
        params: &Params,
        line: usize,
    ) -> std::result::Result<(), Fail> {
        let camera_from_world = self.state.ctm;
        if !(camera_from_world.determinant().abs() > 0.0) {
            return Err(Fail::at(
                line,
                "the camera transform is singular".to_string(),
            ));
        }
        self.named_coordinates
            .insert("camera".to_string(), camera_from_world.inverse());
        let fov = match kind {
            "perspective" => Some(params.float("fov", 90.0)?),
            "orthographic" => None,
            other => {
                self.warn(
                    line,
                    format!("Camera \"{other}\": rendered as a perspective camera of fov 90"),
                );
                Some(90.0)
            }
        };
        if let Some(f) = fov {
            if !(f > 0.0 && f < 180.0) {
                return Err(Fail::at(line, format!("fov {f}: give 0 to 180 degrees")));
            }
        }
        let radius = params.float("lensradius", 0.0)?;
        let focus = params.float("focaldistance", 1e6)?;
        if !(radius >= 0.0) || !(focus > 0.0) {
            return Err(Fail::at(
                line,
                "lensradius must be at least 0 and focaldistance positive".to_string(),
            ));
        }
        let screen_window = match params.numbers("screenwindow", ParamType::Float)? {
            Some(sw) => {
                let window: [f64; 4] = sw.try_into().map_err(|_| {
                    Fail::at(
                        line,
                        format!("screenwindow takes 4 numbers, got {}", sw.len()),
                    )
                })?;
                // Checked in f32, as the camera holds it, so that no window overflows later.
                let valid = screen_window(Some(window), 1.0).is_valid();
                if !valid {
                    return Err(Fail::at(
                        line,
                        format!("screenwindow {window:?}: give x min < x max, y min < y max"),
                    ));
                }
                Some(window)
            }
            None => None,
        };
        let frame_aspect = match params.get("frameaspectratio") {
            None => None,
            Some(_) => {
                let f = params.float("frameaspectratio", 1.0)?;
                if !(f > 0.0 && f.is_finite()) {
                    return Err(Fail::at(
                        line,
                        format!("frameaspectratio {f}: give a positive number"),
                    ));
                }
                Some(f)
            }
        };
        for ignored in ["shutteropen", "shutterclose"] {
            params.float(ignored, 0.0)?;
        }
        self.options.camera = Some(CameraSpec {
            camera_from_world,
            fov,
            screen_window,
            frame_aspect,
            lens: (radius > 0.0).then_some(ThinLens {
                aperture_radius: radius as f32,
                focus_distance: focus as f32,
            }),
            line,
        });
        Ok(())
    }

    fn film(&mut self, kind: &str, params: &Params, line: usize) -> std::result::Result<(), Fail> {
        let w = params.int("xresolution", 1280)?;
        let h = params.int("yresolution", 720)?;
        for (axis, v) in [("xresolution", w), ("yresolution", h)] {
            if !(1..=MAX_RESOLUTION).contains(&v) {
                return Err(Fail::at(
                    line,
                    format!("{axis} {v}: give 1 to {MAX_RESOLUTION} pixels"),
                ));
            }
        }
        self.options.resolution = (w as u32, h as u32);
        if let Some(name) = params.string("filename", ParamType::String)? {
            self.options.output = Some(name.to_string());
        }
        if params.get("cropwindow").is_some() || params.get("pixelbounds").is_some() {
            self.warn(
                line,
                "Film: the whole image is rendered (crop ignored)".to_string(),
            );
        }
        if kind != "rgb" {
            self.warn(line, format!("Film \"{kind}\": an RGB image is written"));
        }
        for p in [
            "iso",
            "exposuretime",
            "whitebalance",
            "diagonal",
            "maxcomponentvalue",
        ] {
            if params.get(p).is_some() {
                self.note_once(
                    "film sensor",
                    line,
                    "Film: sensor parameters (iso, whitebalance, ...) are not applied".to_string(),
                );
            }
        }
        let _ = params.string("sensor", ParamType::String)?;
        let _ = params.bool("savefp16", true)?;
        Ok(())
    }

    fn pixel_filter(
        &mut self,
        kind: &str,
        params: &Params,
        line: usize,
    ) -> std::result::Result<(), Fail> {
        let radius = |default: f64| -> std::result::Result<f32, Fail> {
            let x = params.float("xradius", default)?;
            let y = params.float("yradius", default)?;
            if !(x > 0.0 && y > 0.0 && x <= 16.0) {
                return Err(Fail::at(
                    line,
                    format!("filter radius {x}, {y}: give 0 to 16"),
                ));
            }
            Ok(x.max(y) as f32)
        };
        self.options.filter = match kind {
            "box" => PixelFilter::Box {
                radius: radius(0.5)?,
            },
            "triangle" => PixelFilter::Tent {
                radius: radius(2.0)?,
            },
            "gaussian" => PixelFilter::Gaussian {
                radius: radius(1.5)?,
                sigma: params.float("sigma", 0.5)? as f32,
            },
            "mitchell" => PixelFilter::Mitchell {
                radius: radius(2.0)?,
                b: params.float("B", 1.0 / 3.0)? as f32,
                c: params.float("C", 1.0 / 3.0)? as f32,
            },
            other => {
                self.warn(
                    line,
                    format!("PixelFilter \"{other}\": Mitchell's filter (B = C = 1/3) instead"),
                );
                PixelFilter::Mitchell {
                    radius: radius(2.0)?,
                    b: 1.0 / 3.0,
                    c: 1.0 / 3.0,
                }
            }
        };
        Ok(())
    }

    /// `WorldBegin`: the mirror follows from the camera's handedness (module docs).
    pub(super) fn begin_world(&mut self) {
        self.in_world = true;
        let camera_from_world = self
            .options
            .camera
            .as_ref()
            .map_or(DMat4::IDENTITY, |c| c.camera_from_world);
        self.mirror = if camera_from_world.determinant() < 0.0 {
            DMat4::IDENTITY
        } else {
            MIRROR
        };
    }

    /// Puts the camera, image and settings into the builder.
    pub(super) fn apply_options(&mut self, path: &Path) -> Result<()> {
        let o = self.options.clone();
        let (w, h) = o.resolution;
        self.builder.size(w, h);
        let spec = o.camera.clone().unwrap_or(CameraSpec {
            camera_from_world: DMat4::IDENTITY,
            fov: Some(90.0),
            screen_window: None,
            frame_aspect: None,
            lens: None,
            line: 0,
        });
        let world_from_camera = spec.camera_from_world.inverse();
        let m = self.mirror * world_from_camera;
        let eye = m.transform_point3(DVec3::ZERO);
        let view = m.transform_vector3(DVec3::Z);
        let up = m.transform_vector3(DVec3::Y);
        let (from, at, up) = (eye.as_vec3(), (eye + view).as_vec3(), up.as_vec3());
        let aspect = w as f64 / h as f64;
        let camera_error = |e: crate::scene::BuildError| Error::Parse {
            file: self.place.file.clone(),
            line: spec.line,
            command: "Camera".to_string(),
            message: e.to_string(),
        };
        // pbrt-v4's window, where the file shapes it; otherwise penumbra's own cameras, whose
        // default window is pbrt's (the shorter side spanning [-1, 1]).
        let window = (spec.screen_window.is_some() || spec.frame_aspect.is_some())
            .then(|| screen_window(spec.screen_window, spec.frame_aspect.unwrap_or(aspect)));
        match (spec.fov, window) {
            (Some(fov), Some(window)) => {
                crate::scene::SceneBuilder::check_camera(from, at, up, fov as f32)
                    .map_err(camera_error)?;
                self.builder
                    .camera_with_window(from, at, up, fov as f32, window);
            }
            (Some(fov), None) => {
                // pbrt's fov spans the shorter side of the image.
                let fovy = if aspect >= 1.0 {
                    fov
                } else {
                    2.0 * ((fov.to_radians() * 0.5).tan() / aspect)
                        .atan()
                        .to_degrees()
                };
                crate::scene::SceneBuilder::check_camera(from, at, up, fovy as f32)
                    .map_err(camera_error)?;
                self.builder.camera(from, at, up, fovy as f32);
            }
            (None, Some(window)) => {
                let height = window.y[1] - window.y[0];
                crate::scene::SceneBuilder::check_orthographic_camera(from, at, up, height)
                    .map_err(camera_error)?;
                self.builder
                    .orthographic_camera_with_window(from, at, up, window);
            }
            (None, None) => {
                // The screen window is [-1, 1] on the shorter side.
                let height = if aspect >= 1.0 { 2.0 } else { 2.0 / aspect } as f32;
                crate::scene::SceneBuilder::check_orthographic_camera(from, at, up, height)
                    .map_err(camera_error)?;
                self.builder.orthographic_camera(from, at, up, height);
            }
        }
        let s = &mut self.builder.settings;
        s.lens = spec.lens;
        s.integrator = IntegratorKind::PathTracer;
        s.nee = NextEventEstimation::Mis;
        s.importance_sampling = ImportanceSampling::Brdf;
        s.russian_roulette = true;
        s.max_depth = o.max_depth;
        s.spp = o.spp;
        s.sampler = o.sampler;
        s.filter = o.filter;
        s.light_selection = o.light_selection;
        s.gamma = 2.2;
        s.output = output_name(o.output.as_deref(), path);
        let _ = Vec3::ZERO;
        Ok(())
    }
}

/// pbrt-v4's screen window (`CameraBase` creation, perspective and orthographic alike):
/// `given`, else [-frame, frame] x [-1, 1] for a frame wider than high, [-1, 1] x
/// [-1 / frame, 1 / frame] otherwise (the shorter side spanning [-1, 1]).
fn screen_window(given: Option<[f64; 4]>, frame: f64) -> ScreenWindow {
    let [x0, x1, y0, y1] = given.unwrap_or(if frame > 1.0 {
        [-frame, frame, -1.0, 1.0]
    } else {
        [-1.0, 1.0, -1.0 / frame, 1.0 / frame]
    });
    ScreenWindow {
        x: [x0 as f32, x1 as f32],
        y: [y0 as f32, y1 as f32],
    }
}

/// The image penumbra writes: the film's file where penumbra writes its kind (`.png`,
/// `.exr`), else its stem (or the scene's) with `.png`.
fn output_name(film: Option<&str>, scene: &Path) -> String {
    let stem = |p: &Path| {
        p.file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("render")
            .to_string()
    };
    match film {
        Some(f) => {
            let p = Path::new(f);
            match p
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase)
            {
                Some(e) if e == "png" || e == "exr" => f.to_string(),
                _ => format!("{}.png", stem(p)),
            }
        }
        None => format!("{}.png", stem(scene)),
    }
}
