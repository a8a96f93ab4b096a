//! The messages between the page and the server. The page sends small JSON commands (none
//! names a file: the server chooses where a save goes); the server sends JSON statuses and
//! notices as text, and frames as binary messages: a 16-byte little-endian header (width,
//! height, generation, samples per pixel as u32) and the pixels as RGBA8, rows from the top.

use crate::controls::{Channel, Controls};
use crate::view_camera::ViewCamera;
use serde::{Deserialize, Serialize};

/// A command from a page.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum Command {
    /// Render through this camera (restarts the accumulation).
    Camera {
        /// The new camera.
        camera: ViewCamera,
    },
    /// Back to the scene file's camera.
    Reset,
    /// Focus the thin lens on what the image shows at (x, y), each in [0, 1] from the
    /// top-left corner.
    Focus {
        /// Across, 0 at the left.
        x: f64,
        /// Down, 0 at the top.
        y: f64,
    },
    /// Display settings for frames (never for saved images).
    Display {
        /// Stops of exposure (the frame is scaled by 2^exposure).
        exposure: f32,
        /// Display gamma.
        gamma: f32,
    },
    /// Stop or continue accumulating.
    Pause {
        /// True to stop.
        paused: bool,
    },
    /// Save the canonical accumulation (whole passes) as `png` or `exr`.
    Save {
        /// `png` or `exr`.
        format: String,
    },
    /// Render with this integrator (restarts the accumulation).
    Integrator {
        /// One of the scene format's names (`raytracer`, `pathtracer`, ...).
        name: String,
    },
    /// Render this many samples per pixel (restarts the accumulation).
    Spp {
        /// From 1 to [`crate::controls::MAX_SPP`].
        spp: u64,
    },
    /// Show this channel (restarts the accumulation with the AOV it needs).
    Channel {
        /// `beauty`, `albedo`, `normal` or `depth`.
        channel: Channel,
    },
    /// Denoise the beauty shown and saved (restarts the accumulation with albedo and
    /// normal).
    Denoise {
        /// True to denoise.
        on: bool,
    },
}

impl Command {
    /// Whether the command changes what is rendered (and so cancels the render in flight).
    pub fn restarts(&self) -> bool {
        !matches!(
            self,
            Command::Display { .. } | Command::Pause { .. } | Command::Save { .. }
        )
    }

    /// Refuses values outside their closed sets and ranges before they reach the render
    /// (`denoiser_missing`: why denoising is unavailable, if it is), in words for the page.
    /// Cameras are checked by the render, which knows the image size.
    pub fn check(&self, denoiser_missing: Option<&str>) -> Result<(), String> {
        match self {
            Command::Integrator { name } => Controls::integrator_named(name).map(|_| ()),
            Command::Spp { spp } => Controls::checked_spp(*spp).map(|_| ()),
            Command::Save { format } if !matches!(format.as_str(), "png" | "exr") => {
                Err(format!("save format {format:?}: give png or exr"))
            }
            Command::Denoise { on: true } => match denoiser_missing {
                Some(why) => Err(format!("denoising is unavailable: {why}")),
                None => Ok(()),
            },
            _ => Ok(()),
        }
    }
}

/// The state of the render, sent after every frame and every change.
#[derive(Clone, Debug, Serialize)]
pub struct Status {
    /// Always `"status"`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// Counts restarts: a frame of another generation is of another camera.
    pub generation: u32,
    /// `preview` (reduced size or samples), `passes`, `complete` or `paused`.
    pub stage: &'static str,
    /// Size of the frame sent with this status.
    pub width: u32,
    /// Height of the frame.
    pub height: u32,
    /// The full image's size.
    pub full_width: u32,
    /// The full image's height.
    pub full_height: u32,
    /// Samples per pixel in the frame.
    pub spp: u32,
    /// Samples per pixel in whole passes, what a save writes.
    pub saved_spp: u32,
    /// The render's samples per pixel (the scene's `spp`).
    pub target_spp: u32,
    /// Seconds since the camera last changed.
    pub elapsed: f64,
    /// Millions of rays per second over that time (0 on the GPU, which counts none).
    pub mrays: f64,
    /// Millions of camera samples per second over that time.
    pub msamples: f64,
    /// What renders: `CPU`, or `GPU` and the adapter's name.
    pub device: String,
    /// The camera rendered.
    pub camera: ViewCamera,
    /// The camera as `.test` lines.
    pub camera_text: String,
    /// Whether the camera is the scene file's.
    pub home: bool,
    /// Exposure in stops.
    pub exposure: f32,
    /// Display gamma.
    pub gamma: f32,
    /// Where a save goes.
    pub save_to: String,
    /// The integrator rendering.
    pub integrator: &'static str,
    /// The integrators the page may choose.
    pub integrators: Vec<&'static str>,
    /// The channel shown.
    pub channel: Channel,
    /// Whether the beauty is denoised.
    pub denoise: bool,
    /// Why denoising is unavailable (Open Image Denoise not found), if it is.
    pub denoise_unavailable: Option<String>,
    /// The files watched for changes.
    pub watched: usize,
    /// Why nothing is watched, where nothing is (a scene built in code).
    pub unwatched: Option<String>,
}

/// A notice for every page: a save's result or an error.
#[derive(Clone, Debug, Serialize)]
pub struct Notice<'a> {
    /// Always `"notice"`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// `saved` or `error`.
    pub level: &'static str,
    /// What happened.
    pub message: &'a str,
}

impl Notice<'_> {
    /// The notice as JSON.
    pub fn json(level: &'static str, message: &str) -> String {
        serde_json::to_string(&Notice {
            kind: "notice",
            level,
            message,
        })
        .expect("a notice serialises")
    }
}

/// The binary frame message of RGBA8 `pixels`.
pub fn frame_message(width: u32, height: u32, generation: u32, spp: u32, rgba: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(16 + rgba.len());
    for v in [width, height, generation, spp] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(rgba);
    out
}
