//! Where a render's beauty and AOVs are written, by `penumbra render --aov` and by the Python
//! package alike: one EXR with the beauty's `R,G,B` and a layer per AOV (and, after
//! denoising, the beauty before it as `raw.R/G/B`), or the beauty's PNG with one PNG per AOV
//! beside it (`OUT.albedo.png`, ...). Every file is reserved before rendering (an unwritable
//! path fails first) and written atomically.

use super::image::{AovImage, AovPlane};
use super::AovSet;
use crate::denoise::channels::RAW_LAYER;
use crate::error::{Error, Result};
use crate::film::exr_channels::RGB;
use crate::film::{Image, ImageFormat, OutputFile};
use std::path::{Path, PathBuf};

/// The files a render writes, reserved.
pub struct AovFiles {
    beauty: OutputFile,
    format: ImageFormat,
    /// PNG only: one file per AOV, in the set's order.
    planes: Vec<OutputFile>,
}

/// `OUT.NAME.png` beside the beauty's `OUT.png`.
pub fn side_path(beauty: &Path, name: &str) -> PathBuf {
    let stem = beauty.file_stem().unwrap_or_default().to_string_lossy();
    beauty.with_file_name(format!("{stem}.{name}.png"))
}

impl AovFiles {
    /// Reserves the beauty's file `path` (in `format`) and, for PNG, one per AOV of `aovs`.
    pub fn reserve(path: &Path, format: ImageFormat, aovs: AovSet) -> Result<AovFiles> {
        let beauty = OutputFile::create(path)?;
        let planes = match format {
            ImageFormat::Exr => Vec::new(),
            ImageFormat::Png => aovs
                .iter()
                .map(|a| OutputFile::create(&side_path(path, a.name())))
                .collect::<Result<_>>()?,
        };
        Ok(AovFiles {
            beauty,
            format,
            planes,
        })
    }

    /// Writes the beauty and the AOVs of `image` (`gamma` for the PNGs of colours; the
    /// image's AOVs must be those reserved), and in an EXR the beauty before denoising,
    /// `raw`, as `raw.R/G/B`.
    pub fn write(self, image: &AovImage, raw: Option<&Image>, gamma: f32) -> Result<()> {
        if image.planes.is_empty() {
            return self.beauty.write_image(&image.beauty, self.format, gamma);
        }
        match self.format {
            ImageFormat::Exr => {
                let mut channels = image.to_channel_image();
                if let Some(raw) = raw {
                    let path = self.beauty.path().display().to_string();
                    channels
                        .push_layer(RAW_LAYER, RGB, &raw.interleaved())
                        .map_err(|message| Error::Image { path, message })?;
                }
                self.beauty.write_channel_exr(&channels)
            }
            ImageFormat::Png => {
                self.beauty.write_png(&image.beauty, gamma)?;
                let (w, h) = (image.beauty.width, image.beauty.height);
                for (file, plane) in self.planes.into_iter().zip(&image.planes) {
                    write_png_plane(file, plane, w, h, gamma)?;
                }
                Ok(())
            }
        }
    }
}

/// One AOV as an 8-bit PNG, mapped as [`AovPlane::to_rgb8`] states.
fn write_png_plane(
    file: OutputFile,
    plane: &AovPlane,
    width: u32,
    height: u32,
    gamma: f32,
) -> Result<()> {
    file.write_rgb8(&plane.to_rgb8(width, height, gamma), width, height)
}
