//! Denoising a render as it finishes (`penumbra render --denoise`): the beauty with the
//! render's own albedo and normal AOVs, which the render must have been asked for.

use super::{DenoiseInput, DenoiseOptions, Denoiser};
use crate::aov::{Aov, AovImage, AovSet};
use crate::error::{Error, Result};
use crate::film::Image;

/// The AOVs a render to be denoised needs beside those asked for: albedo and normal.
pub fn with_denoiser_features(aovs: AovSet) -> AovSet {
    let features = AovSet::of(&[Aov::Albedo, Aov::Normal]);
    AovSet::from_bits(aovs.bits() | features.bits()).expect("both sets are of known AOVs")
}

impl Denoiser {
    /// The denoised beauty of `image`, with its albedo and normal AOVs as the auxiliary
    /// buffers (prefiltered or not as `options` says).
    pub fn denoise_render(&self, image: &AovImage, options: &DenoiseOptions) -> Result<Image> {
        let (albedo, normal) = image.denoiser_features().ok_or_else(|| {
            Error::Denoise("the render has no albedo and normal AOVs to denoise with".into())
        })?;
        let beauty = &image.beauty;
        let color = beauty.interleaved();
        let input = DenoiseInput {
            width: beauty.width as usize,
            height: beauty.height as usize,
            color: &color,
            albedo: Some(albedo),
            normal: Some(normal),
        };
        let out = self.denoise(&input, options)?;
        Ok(Image::from_interleaved(beauty.width, beauty.height, &out))
    }
}
