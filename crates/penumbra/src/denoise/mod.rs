//! Denoising with Intel Open Image Denoise 2, loaded at run time.
//!
//! [`Denoiser::load`] finds `libOpenImageDenoise.so.2` (see [`library`] for where it looks)
//! and creates OIDN's default device (a supported GPU, else the CPU); a missing library is an
//! [`Error::Denoise`] listing every place looked in. [`Denoiser::denoise`] runs OIDN's `RT`
//! filter on a linear HDR beauty (`hdr` on, three floats per pixel, rows from the top), with
//! optional albedo and normal buffers. With both, and [`DenoiseOptions::prefilter`] on (the
//! default), the auxiliary buffers are first denoised in place by filters of their own and the
//! beauty filter is told so (`cleanAux`): OIDN's recommendation for final frames, as noise in
//! the albedo and normal would otherwise be kept as detail.
//!
//! Non-finite input values (NaN, infinities) are replaced by 0 before OIDN sees them: OIDN
//! documents no behaviour for them, and one such pixel would otherwise spread through the
//! network's receptive field. The caller keeps its own undenoised beauty (`raw.*`).

pub mod api;
pub mod channels;
pub mod device;
pub mod library;
pub mod render;

use crate::error::{Error, Result};
use device::Device;
use library::{Location, Search};

/// OIDN's filter quality (`quality`): higher is slower and closer to the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Quality {
    /// `OIDN_QUALITY_HIGH`, for final frames.
    #[default]
    High,
    /// `OIDN_QUALITY_BALANCED`, for interactive use.
    Balanced,
    /// `OIDN_QUALITY_FAST`, for previews.
    Fast,
}

impl Quality {
    /// The C enum value.
    fn value(self) -> i32 {
        match self {
            Quality::High => api::quality::HIGH,
            Quality::Balanced => api::quality::BALANCED,
            Quality::Fast => api::quality::FAST,
        }
    }
}

/// How to denoise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DenoiseOptions {
    /// The filters' quality.
    pub quality: Quality,
    /// Whether to denoise the albedo and normal buffers first (and set `cleanAux`); ignored
    /// without them.
    pub prefilter: bool,
}

impl Default for DenoiseOptions {
    fn default() -> Self {
        DenoiseOptions {
            quality: Quality::High,
            prefilter: true,
        }
    }
}

/// The buffers to denoise: three floats per pixel each, `width * height` pixels.
#[derive(Clone, Copy, Debug)]
pub struct DenoiseInput<'a> {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The noisy linear beauty (RGB).
    pub color: &'a [f32],
    /// The albedo (RGB in [0, 1]), if rendered.
    pub albedo: Option<&'a [f32]>,
    /// The shading normal (XYZ, any space), if rendered; needs `albedo` too.
    pub normal: Option<&'a [f32]>,
}

impl<'a> DenoiseInput<'a> {
    /// The beauty alone, `width x height` pixels of three floats.
    pub fn beauty(width: usize, height: usize, color: &'a [f32]) -> Self {
        DenoiseInput {
            width,
            height,
            color,
            albedo: None,
            normal: None,
        }
    }

    /// An error message where the buffers do not fit the size or each other; checked by
    /// [`Denoiser::denoise`], and callable before loading anything.
    pub fn validate(&self) -> std::result::Result<(), String> {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 {
            return Err(format!("an image of {w}x{h} pixels has nothing to denoise"));
        }
        let want = w
            .checked_mul(h)
            .and_then(|n| n.checked_mul(3))
            .ok_or_else(|| format!("{w}x{h} is too large"))?;
        let buffers = [
            ("beauty", Some(self.color)),
            ("albedo", self.albedo),
            ("normal", self.normal),
        ];
        for (name, buffer) in buffers {
            if let Some(b) = buffer {
                if b.len() != want {
                    return Err(format!(
                        "the {name} has {} values; {w}x{h} pixels of 3 channels need {want}",
                        b.len()
                    ));
                }
            }
        }
        if self.normal.is_some() && self.albedo.is_none() {
            return Err(
                "a normal buffer needs an albedo buffer too (Open Image Denoise takes the \
                 normal only beside the albedo)"
                    .to_string(),
            );
        }
        Ok(())
    }
}

/// A loaded Open Image Denoise and a device on which to run it.
pub struct Denoiser {
    device: Device,
    location: Location,
}

impl Denoiser {
    /// Loads the library from where the environment says ([`Search::from_env`]).
    pub fn load() -> Result<Denoiser> {
        Denoiser::load_with(&Search::from_env())
    }

    /// Loads the library from the first place of `search` that has it.
    pub fn load_with(search: &Search) -> Result<Denoiser> {
        let location = search.find().map_err(|e| Error::Denoise(e.to_string()))?;
        let api = library::load(&location).map_err(Error::Denoise)?;
        let device = Device::new(api)?;
        Ok(Denoiser { device, location })
    }

    /// Where the library was loaded from.
    pub fn location(&self) -> &Location {
        &self.location
    }

    /// The device's type: `CPU`, `CUDA`, ...
    pub fn device_type(&self) -> &'static str {
        self.device.type_name()
    }

    /// The denoised beauty, three floats per pixel as `input.color`.
    pub fn denoise(&self, input: &DenoiseInput<'_>, options: &DenoiseOptions) -> Result<Vec<f32>> {
        input.validate().map_err(Error::Denoise)?;
        let (w, h) = (input.width, input.height);
        let d = &self.device;
        let color = d.buffer_from(&finite(input.color))?;
        let albedo = input
            .albedo
            .map(|a| d.buffer_from(&finite(a)))
            .transpose()?;
        let normal = input
            .normal
            .map(|n| d.buffer_from(&finite(n)))
            .transpose()?;
        let output = d.buffer_from(&vec![0.0; input.color.len()])?;
        let prefilter = options.prefilter && albedo.is_some();
        if prefilter {
            for (name, buffer) in [("albedo", &albedo), ("normal", &normal)] {
                if let Some(buffer) = buffer {
                    let f = d.filter("RT")?;
                    f.image(name, buffer, w, h)?;
                    f.image("output", buffer, w, h)?;
                    f.set_int("quality", options.quality.value())?;
                    f.run(name)?;
                }
            }
        }
        let f = d.filter("RT")?;
        f.image("color", &color, w, h)?;
        if let Some(a) = &albedo {
            f.image("albedo", a, w, h)?;
        }
        if let Some(n) = &normal {
            f.image("normal", n, w, h)?;
        }
        f.image("output", &output, w, h)?;
        f.set_bool("hdr", true)?;
        f.set_bool("cleanAux", prefilter)?;
        f.set_int("quality", options.quality.value())?;
        f.run("beauty")?;
        output.read()
    }
}

/// `values` with every non-finite value replaced by 0.
fn finite(values: &[f32]) -> Vec<f32> {
    values
        .iter()
        .map(|&v| if v.is_finite() { v } else { 0.0 })
        .collect()
}

#[cfg(test)]
mod tests;
