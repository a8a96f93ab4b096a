//! Reading texture files: PNG, JPEG and TGA, 8 or 16 bits per channel, grey, grey and
//! alpha, RGB or RGBA, through the `image` crate, into a [`MipImage`] in the file's own
//! precision.
//!
//! Bad input is refused with an error that names the file, before anything large is
//! allocated where the header already tells: a missing or empty file, an unknown format,
//! corrupt or truncated data, an empty image, more than [`MAX_SIDE`] texels per side, or more
//! than [`MAX_DECODE_BYTES`] of decoded texels. Colour profiles and gamma chunks are not
//! read: the caller says which colour space the texels are in.

#[cfg(test)]
mod tests;

use super::mip::{check_size, MipImage, MAX_SIDE};
use super::ColorSpace;
use crate::error::{Error, Result};
use image::{ColorType, DynamicImage, ImageDecoder, ImageError, ImageFormat, ImageReader};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// The most bytes that one texture's decoded texels (and the decoder's own buffers, where it
/// counts them) may take: 1 GiB, a 16k x 16k RGBA image at 8 bits.
pub const MAX_DECODE_BYTES: u64 = 1 << 30;

impl MipImage {
    /// Reads a PNG, JPEG or TGA file into an image with its pyramid; `space` says how its
    /// colour channels are encoded (alpha is always linear).
    ///
    /// The format is recognised by the file's first bytes, or for TGA (which has no
    /// signature) by its extension.
    pub fn open(path: &Path, space: ColorSpace) -> Result<MipImage> {
        let name = path.display().to_string();
        let read_error = |source| Error::Read {
            path: name.clone(),
            source,
        };
        let file = File::open(path).map_err(read_error)?;
        if file.metadata().map_err(read_error)?.len() == 0 {
            return Err(Error::Texture {
                path: name.clone(),
                message: "the file is empty".to_string(),
            });
        }
        let mut reader = ImageReader::new(BufReader::new(file));
        if let Ok(format) = ImageFormat::from_path(path) {
            reader.set_format(format);
        }
        decode(reader, &name, space)
    }

    /// [`MipImage::open`] of an image file's bytes held in memory (an image embedded in a
    /// glTF file); `name` names it in messages. The format is recognised by the first bytes
    /// (TGA, which has none, only when `tga` says so).
    pub fn decode_bytes(
        bytes: &[u8],
        name: &str,
        space: ColorSpace,
        tga: bool,
    ) -> Result<MipImage> {
        if bytes.is_empty() {
            return Err(Error::Texture {
                path: name.to_string(),
                message: "the image is empty".to_string(),
            });
        }
        let mut reader = ImageReader::new(std::io::Cursor::new(bytes));
        if tga {
            reader.set_format(ImageFormat::Tga);
        }
        decode(reader, name, space)
    }
}

/// Decodes what `reader` reads (its format set where known from outside) into a texture.
fn decode<R: std::io::BufRead + std::io::Seek>(
    reader: ImageReader<R>,
    name: &str,
    space: ColorSpace,
) -> Result<MipImage> {
    let name = name.to_string();
    let refuse = |message: String| Error::Texture {
        path: name.clone(),
        message,
    };
    let read_error = |source| Error::Read {
        path: name.clone(),
        source,
    };
    let mut reader = reader.with_guessed_format().map_err(read_error)?;
    match reader.format() {
        Some(ImageFormat::Png | ImageFormat::Jpeg | ImageFormat::Tga) => {}
        Some(other) => {
            return Err(refuse(format!(
                "{} images cannot be textures (PNG, JPEG or TGA expected)",
                other.extensions_str().first().unwrap_or(&"these")
            )))
        }
        None => {
            return Err(refuse(
                "unknown image format (PNG, JPEG or TGA expected)".to_string(),
            ))
        }
    }
    // The memory cap holds while the header is read; the sides are checked here first,
    // to say what they are, then handed to the decoder too.
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    reader.limits(limits.clone());
    let mut decoder = reader.into_decoder().map_err(|e| refuse(describe(&e)))?;
    let (width, height) = decoder.dimensions();
    check_size(width, height).map_err(&refuse)?;
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    decoder
        .set_limits(limits)
        .map_err(|e| refuse(describe(&e)))?;
    let bytes = decoder.total_bytes();
    if bytes > MAX_DECODE_BYTES {
        return Err(refuse(format!(
            "{width} x {height} texels would take {:.2} GiB decoded, more than the texture \
                 limit of {} GiB",
            bytes as f64 / (1u64 << 30) as f64,
            MAX_DECODE_BYTES >> 30
        )));
    }
    let colour = decoder.color_type();
    if !matches!(
        colour,
        ColorType::L8
            | ColorType::La8
            | ColorType::Rgb8
            | ColorType::Rgba8
            | ColorType::L16
            | ColorType::La16
            | ColorType::Rgb16
            | ColorType::Rgba16
    ) {
        return Err(refuse(format!(
            "{colour:?} texels are not supported (8 or 16 bits per channel expected)"
        )));
    }
    let image = DynamicImage::from_decoder(decoder).map_err(|e| refuse(describe(&e)))?;
    let u8s = |c, data| MipImage::from_decoded_u8(width, height, c, data, space, &name);
    let u16s = |c, data| MipImage::from_decoded_u16(width, height, c, data, space, &name);
    match image {
        DynamicImage::ImageLuma8(b) => u8s(1, b.into_raw()),
        DynamicImage::ImageLumaA8(b) => u8s(2, b.into_raw()),
        DynamicImage::ImageRgb8(b) => u8s(3, b.into_raw()),
        DynamicImage::ImageRgba8(b) => u8s(4, b.into_raw()),
        DynamicImage::ImageLuma16(b) => u16s(1, b.into_raw()),
        DynamicImage::ImageLumaA16(b) => u16s(2, b.into_raw()),
        DynamicImage::ImageRgb16(b) => u16s(3, b.into_raw()),
        DynamicImage::ImageRgba16(b) => u16s(4, b.into_raw()),
        other => Err(refuse(format!(
            "{:?} texels are not supported (8 or 16 bits per channel expected)",
            other.color()
        ))),
    }
}

/// The decoder's complaint, said as what it means for the file.
fn describe(e: &ImageError) -> String {
    match e {
        ImageError::Decoding(_) | ImageError::IoError(_) => {
            format!("corrupt or truncated image data: {e}")
        }
        ImageError::Limits(_) => format!(
            "{e} (a texture may take at most {MAX_SIDE} texels per side and {} GiB decoded)",
            MAX_DECODE_BYTES >> 30
        ),
        ImageError::Unsupported(_) => format!("unsupported image: {e}"),
        _ => e.to_string(),
    }
}
