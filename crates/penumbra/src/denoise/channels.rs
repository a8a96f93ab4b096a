//! Denoising a named-channel image (an EXR file's channels): the beauty `R, G, B` with the
//! albedo and normal layers, the result written back as `R, G, B` beside the input beauty as
//! `raw.R/G/B`, every other channel kept. Used by `penumbra denoise` and by `render --denoise`.

use super::{DenoiseInput, DenoiseOptions, Denoiser};
use crate::error::Result;
use crate::film::exr_channels::{ChannelImage, ChannelSamples, RGB};

/// The layer the albedo is read from unless another is named.
pub const DEFAULT_ALBEDO_LAYER: &str = "albedo";
/// The layer the normal is read from unless another is named.
pub const DEFAULT_NORMAL_LAYER: &str = "normal";
/// The layer the undenoised beauty is kept in.
pub const RAW_LAYER: &str = "raw";

/// Where an auxiliary buffer comes from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum LayerChoice {
    /// The default layer ([`DEFAULT_ALBEDO_LAYER`], [`DEFAULT_NORMAL_LAYER`]), where present.
    #[default]
    Default,
    /// This layer, which must be present.
    Named(String),
    /// None: the beauty is denoised without this buffer.
    Off,
}

/// The layers of the albedo and the normal.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AuxLayers {
    /// The albedo's layer.
    pub albedo: LayerChoice,
    /// The normal's layer.
    pub normal: LayerChoice,
}

/// An image checked and split into the denoiser's buffers, before any denoising.
#[derive(Clone, Debug)]
pub struct PreparedImage {
    image: ChannelImage,
    color: Vec<f32>,
    albedo: Option<Vec<f32>>,
    normal: Option<Vec<f32>>,
}

impl PreparedImage {
    /// Takes the beauty and the auxiliary layers `layers` chooses from `image`. A normal
    /// without an albedo is an error where named (OIDN takes none); a default normal without
    /// an albedo is left out.
    pub fn new(
        image: ChannelImage,
        layers: &AuxLayers,
    ) -> std::result::Result<PreparedImage, String> {
        let color = image
            .layer_interleaved_as("", &[RGB])
            .map_err(|e| format!("no beauty to denoise: {e}"))?;
        let aux = |choice: &LayerChoice, default: &str| match choice {
            LayerChoice::Named(layer) => image.layer_interleaved(layer).map(Some),
            LayerChoice::Default if image.has_layer(default) => {
                image.layer_interleaved(default).map(Some)
            }
            LayerChoice::Default | LayerChoice::Off => Ok(None),
        };
        let albedo = aux(&layers.albedo, DEFAULT_ALBEDO_LAYER)?;
        let mut normal = aux(&layers.normal, DEFAULT_NORMAL_LAYER)?;
        if albedo.is_none() && layers.normal == LayerChoice::Default {
            normal = None;
        }
        let prepared = PreparedImage {
            image,
            color,
            albedo,
            normal,
        };
        prepared.input().validate()?;
        Ok(prepared)
    }

    /// The buffers for [`Denoiser::denoise`].
    pub fn input(&self) -> DenoiseInput<'_> {
        DenoiseInput {
            width: self.image.width as usize,
            height: self.image.height as usize,
            color: &self.color,
            albedo: self.albedo.as_deref(),
            normal: self.normal.as_deref(),
        }
    }

    /// Which auxiliary buffers go in: `(albedo, normal)`.
    pub fn has_aux(&self) -> (bool, bool) {
        (self.albedo.is_some(), self.normal.is_some())
    }

    /// Denoises the beauty and returns the image with it as `R, G, B`, the input beauty as
    /// `raw.R/G/B` (an input that already has a `raw` layer keeps it: that is the beauty
    /// before the first denoising) and every other channel as it was.
    pub fn denoise(self, denoiser: &Denoiser, options: &DenoiseOptions) -> Result<ChannelImage> {
        let denoised = denoiser.denoise(&self.input(), options)?;
        Ok(self.with_beauty(&denoised))
    }

    /// The image with `denoised` (three floats per pixel) as its beauty; see [`Self::denoise`].
    pub fn with_beauty(self, denoised: &[f32]) -> ChannelImage {
        let mut image = self.image;
        let keep_raw = !image.has_layer(RAW_LAYER);
        if keep_raw {
            image
                .push_layer(RAW_LAYER, RGB, &self.color)
                .expect("the raw layer is new and of the beauty's size");
        }
        for (c, name) in RGB.iter().enumerate() {
            let plane = denoised.iter().skip(c).step_by(3).copied().collect();
            let channel = image
                .channels
                .iter_mut()
                .find(|ch| ch.name == *name)
                .expect("the beauty's channels were found");
            channel.samples = ChannelSamples::F32(plane);
        }
        image
    }
}
