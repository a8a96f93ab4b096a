//! From a render to what the pages see and what a save writes. Frames show the channel the
//! page chose with the mappings of `docs/aovs.md` (the beauty with the display's exposure
//! and gamma, denoised where asked; albedo, normal and depth as their PNGs map them). A save
//! writes what `penumbra render --aov CHANNEL [--denoise]` writes for the same camera,
//! integrator and spp, through the same [`AovFiles`].

use crate::controls::Channel;
use crate::hub::Hub;
use crate::protocol::{frame_message, Notice};
use crate::save::SaveTarget;
use crate::view_state::{Saved, Shown, ViewState};
use penumbra::aov::files::AovFiles;
use penumbra::aov::{AovImage, AovSet};
use penumbra::denoise::{DenoiseOptions, Denoiser};
use penumbra::error::{Error, Result};
use penumbra::film::ImageFormat;
use std::path::PathBuf;

/// A frame of `image` at `spp` for the pages, denoised first where the controls ask and a
/// denoiser is loaded (a failure is shown on the pages, and the frame undenoised).
pub(crate) fn shown(
    state: &ViewState,
    hub: &Hub,
    image: AovImage,
    spp: u32,
    stage: &'static str,
) -> Shown {
    let denoised = match (&state.denoiser, state.controls) {
        (Ok(d), c) if c.denoise && c.channel == Channel::Beauty => {
            match d.denoise_render(&image, &DenoiseOptions::default()) {
                Ok(clean) => Some(clean),
                Err(e) => {
                    hub.notify(Notice::json("error", &e.to_string()));
                    None
                }
            }
        }
        _ => None,
    };
    Shown {
        image,
        denoised,
        spp,
        stage,
    }
}

/// Publishes `shown` as RGBA8 with its status, and keeps it as the frame shown.
pub(crate) fn publish(state: &mut ViewState, hub: &Hub, shown: Shown) {
    let rgb = display_rgb8(state, &shown);
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|c| [c[0], c[1], c[2], 255])
        .collect();
    let (w, h) = (shown.image.beauty.width, shown.image.beauty.height);
    let frame = frame_message(w, h, state.generation, shown.spp, &rgba);
    let status = state.status(w, h, shown.spp, shown.stage);
    hub.publish(status, Some(frame));
    state.shown = Some(shown);
}

/// The frame's pixels as 8-bit RGB rows: the chosen channel, mapped for display.
fn display_rgb8(state: &ViewState, shown: &Shown) -> Vec<u8> {
    let (w, h) = (shown.image.beauty.width, shown.image.beauty.height);
    let plane = state
        .controls
        .channel
        .aov()
        .and_then(|a| shown.image.plane(a));
    if let Some(plane) = plane {
        return plane.to_rgb8(w, h, state.gamma);
    }
    let beauty = shown.denoised.as_ref().unwrap_or(&shown.image.beauty);
    let scale = 2f32.powf(state.exposure);
    match scale == 1.0 {
        true => beauty.to_rgb8(state.gamma),
        false => {
            let mut scaled = beauty.clone();
            scaled.pixels.iter_mut().for_each(|p| *p *= scale);
            scaled.to_rgb8(state.gamma)
        }
    }
}

/// Writes `saved` as `penumbra render` would with the same controls: the beauty (denoised
/// where they ask, an EXR keeping the noisy one as `raw`) and its AOVs (layers of an EXR, or
/// PNGs beside the PNG). Returns the beauty's path.
pub(crate) fn save(
    target: &SaveTarget,
    saved: &Saved,
    format: ImageFormat,
    gamma: f32,
    denoiser: Option<&Denoiser>,
) -> Result<PathBuf> {
    let (path, format) = target.path(saved.spp, format);
    let aovs: Vec<_> = saved.image.planes.iter().map(|p| p.aov).collect();
    let outputs = AovFiles::reserve(&path, format, AovSet::of(&aovs))?;
    let mut image = saved.image.clone();
    let raw = match (saved.controls.denoise, denoiser) {
        (false, _) => None,
        (true, Some(d)) => {
            let clean = d.denoise_render(&image, &DenoiseOptions::default())?;
            Some(std::mem::replace(&mut image.beauty, clean))
        }
        (true, None) => return Err(Error::Denoise("no denoiser is loaded".into())),
    };
    outputs.write(&image, raw.as_ref(), gamma)?;
    Ok(path)
}
