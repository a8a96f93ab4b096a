//! Images of linear radiance and their atomic output: 8-bit PNG (display-referred: gamma,
//! clamped) or linear OpenEXR (scene-referred: 32-bit float, as rendered; see [`exr`]).

use crate::error::{Error, Result};
use crate::math::Vec3;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub mod exr;
pub mod exr_channels;

/// The image file formats, chosen by the output file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// `.png`: 8-bit RGB, encoded as c^(1/gamma) and clamped to [0, 1].
    Png,
    /// `.exr`: linear 32-bit float RGB, no gamma, no clamping.
    Exr,
}

impl ImageFormat {
    /// The format named by `path`'s extension (any case), if it is one.
    pub fn from_path(path: &Path) -> Option<ImageFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(ImageFormat::Png),
            "exr" => Some(ImageFormat::Exr),
            _ => None,
        }
    }
}

/// An image of linear RGB radiance, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels, row-major from the top-left.
    pub pixels: Vec<Vec3>,
}

impl Image {
    /// The pixels as interleaved floats, three per pixel (row-major from the top-left), as
    /// EXR layers and the denoiser take them.
    pub fn interleaved(&self) -> Vec<f32> {
        self.pixels.iter().flat_map(|p| p.to_array()).collect()
    }

    /// A `width x height` image of interleaved floats, three per pixel (extra values ignored).
    pub fn from_interleaved(width: u32, height: u32, values: &[f32]) -> Image {
        Image {
            width,
            height,
            pixels: values
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect(),
        }
    }

    /// A black image.
    pub fn new(width: u32, height: u32) -> Self {
        Image {
            width,
            height,
            pixels: vec![Vec3::ZERO; width as usize * height as usize],
        }
    }

    /// The pixel in row `y`, column `x`.
    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// 8-bit RGB: encoded as c^(1/gamma), clamped to [0, 1], rounded to the nearest level.
    pub fn to_rgb8(&self, gamma: f32) -> Vec<u8> {
        let inv = 1.0 / gamma;
        let encode = |c: f32| -> u8 {
            let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
            let c = if inv == 1.0 { c } else { c.powf(inv) };
            (c * 255.0 + 0.5) as u8
        };
        self.pixels
            .iter()
            .flat_map(|p| [encode(p.x), encode(p.y), encode(p.z)])
            .collect()
    }
}

/// An output file reserved before rendering and replaced atomically when written.
///
/// [`OutputFile::create`] opens a temporary file beside the target, so an unwritable path fails
/// before any work is done; [`OutputFile::write_png`] fills it, flushes it to disk and renames
/// it over the target, so a crash never leaves a truncated image. Dropped unwritten, it removes
/// its temporary file.
#[derive(Debug)]
pub struct OutputFile {
    target: PathBuf,
    temp: PathBuf,
    file: Option<File>,
}

impl OutputFile {
    /// Reserves `target` (an existing file there stays untouched until the rename).
    pub fn create(target: &Path) -> Result<OutputFile> {
        let name = target.file_name().ok_or_else(|| Error::Write {
            path: target.display().to_string(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
        })?;
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".{}.tmp", std::process::id()));
        let temp = target.with_file_name(temp_name);
        let file = File::create(&temp).map_err(|source| Error::Write {
            path: target.display().to_string(),
            source,
        })?;
        Ok(OutputFile {
            target: target.to_path_buf(),
            temp,
            file: Some(file),
        })
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// Writes `image` as 8-bit PNG and moves it into place.
    pub fn write_png(self, image: &Image, gamma: f32) -> Result<()> {
        self.write_rgb8(&image.to_rgb8(gamma), image.width, image.height)
    }

    /// Writes 8-bit RGB pixels `rgb` (`width * height * 3` bytes, rows from the top) as PNG
    /// and moves the file into place.
    pub fn write_rgb8(self, rgb: &[u8], width: u32, height: u32) -> Result<()> {
        let png = self.encode(rgb, width, height)?;
        self.write_bytes(&png)
    }

    /// Writes `image` in `format` and moves it into place; `gamma` applies to PNG only.
    pub fn write_image(self, image: &Image, format: ImageFormat, gamma: f32) -> Result<()> {
        match format {
            ImageFormat::Png => self.write_png(image, gamma),
            ImageFormat::Exr => self.write_exr(image),
        }
    }

    /// Writes `bytes`, flushes them to disk and moves the file into place.
    pub fn write_bytes(mut self, bytes: &[u8]) -> Result<()> {
        let path = self.target.display().to_string();
        let io_err = |source| Error::Write {
            path: path.clone(),
            source,
        };
        let file = self
            .file
            .take()
            .expect("an unwritten output holds its file");
        let mut w = BufWriter::new(file);
        w.write_all(bytes).map_err(io_err)?;
        let file = w.into_inner().map_err(|e| io_err(e.into_error()))?;
        file.sync_all().map_err(io_err)?;
        drop(file);
        std::fs::rename(&self.temp, &self.target).map_err(io_err)?;
        Ok(())
    }

    fn encode(&self, rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
        let mut bytes = Vec::new();
        let enc = image::codecs::png::PngEncoder::new(&mut bytes);
        image::ImageEncoder::write_image(enc, rgb, width, height, image::ExtendedColorType::Rgb8)
            .map_err(|e| Error::Image {
            path: self.target.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(bytes)
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if self.file.take().is_some() || self.temp.exists() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantisation_clamps_and_rounds() {
        let img = Image {
            width: 4,
            height: 1,
            pixels: vec![
                Vec3::new(-1.0, 0.5, 2.0),
                Vec3::splat(f32::NAN),
                Vec3::splat(1.0 / 255.0),
                Vec3::splat(0.25),
            ],
        };
        let b = img.to_rgb8(1.0);
        assert_eq!(&b[0..3], &[0, 128, 255]);
        assert_eq!(&b[3..6], &[0, 0, 0]);
        assert_eq!(b[6], 1);
        // Gamma 2: 0.25 encodes as 0.5.
        assert_eq!(img.to_rgb8(2.0)[9], 128);
    }

    #[test]
    fn formats_follow_the_extension() {
        let f = |p: &str| ImageFormat::from_path(Path::new(p));
        assert_eq!(f("a.png"), Some(ImageFormat::Png));
        assert_eq!(f("dir.x/a.PNG"), Some(ImageFormat::Png));
        assert_eq!(f("a.exr"), Some(ImageFormat::Exr));
        assert_eq!(f("a.Exr"), Some(ImageFormat::Exr));
        for other in ["a.jpg", "a", "exr", "a.exr.tmp", ".exr"] {
            assert_eq!(f(other), None, "{other}");
        }
    }

    #[test]
    fn png_is_written_atomically_and_reads_back() {
        let dir = std::env::temp_dir().join(format!("penumbra-film-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.png");
        let mut img = Image::new(3, 2);
        img.pixels[4] = Vec3::new(1.0, 0.0, 0.5);
        let out = OutputFile::create(&target).unwrap();
        assert!(!target.exists(), "nothing at the target until written");
        out.write_png(&img, 1.0).unwrap();
        let back = image::open(&target).unwrap().to_rgb8();
        assert_eq!(back.dimensions(), (3, 2));
        assert_eq!(back.get_pixel(1, 1).0, [255, 0, 128]);
        let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "no temporary file left behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_output_fails_before_rendering_and_cleans_up() {
        assert!(OutputFile::create(Path::new("/nonexistent-dir/x.png")).is_err());
        let dir = std::env::temp_dir().join(format!("penumbra-film-drop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        drop(OutputFile::create(&dir.join("y.png")).unwrap());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
