//! Reading environment images: Radiance `.hdr` through the `image` crate, OpenEXR `.exr`
//! through the `exr` crate. Sizes are checked from the header, before any texel is decoded,
//! so that a corrupt or hostile header cannot ask for a huge allocation.

use super::check_size;
use crate::error::{Error, Result};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// An [`Error::Read`] naming `path`, for a file that opened but does not hold a usable image.
pub(super) fn invalid(path: &Path, message: impl Into<String>) -> Error {
    Error::Read {
        path: path.display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, message.into()),
    }
}

/// Opens `path`, naming it in the error.
fn open(path: &Path) -> Result<File> {
    File::open(path).map_err(|source| Error::Read {
        path: path.display().to_string(),
        source,
    })
}

/// The image at `path` as (width, height, linear RGB row by row from the top), by its
/// extension (`.hdr` or `.exr`, any case).
pub(super) fn read_image(path: &Path) -> Result<(usize, usize, Vec<f32>)> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext.eq_ignore_ascii_case("hdr") {
        read_hdr(path)
    } else if ext.eq_ignore_ascii_case("exr") {
        read_exr(path)
    } else {
        Err(Error::Unsupported(format!(
            "{}: unknown environment map format (expected a Radiance .hdr or an OpenEXR .exr \
             file)",
            path.display()
        )))
    }
}

/// A Radiance RGBE file.
fn read_hdr(path: &Path) -> Result<(usize, usize, Vec<f32>)> {
    use image::ImageDecoder;
    let file = open(path)?;
    let decoder = image::codecs::hdr::HdrDecoder::new(BufReader::new(file))
        .map_err(|e| invalid(path, format!("not a readable Radiance HDR file: {e}")))?;
    let (w, h) = decoder.dimensions();
    let (width, height) = (w as usize, h as usize);
    check_size(width, height).map_err(|m| invalid(path, m))?;
    let image = image::DynamicImage::from_decoder(decoder)
        .map_err(|e| invalid(path, format!("cannot decode the Radiance HDR texels: {e}")))?;
    let rgb = image.into_rgb32f().into_raw();
    if rgb.len() != 3 * width * height {
        return Err(invalid(
            path,
            "the decoder returned a wrong number of texels",
        ));
    }
    Ok((width, height, rgb))
}

/// Texels of an OpenEXR layer as they are read.
struct ExrTexels {
    width: usize,
    rgb: Vec<f32>,
}

/// The first layer of an OpenEXR file that has R, G and B channels, as f32 (half and u32
/// samples converted); alpha, where there is one, is ignored.
fn read_exr(path: &Path) -> Result<(usize, usize, Vec<f32>)> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    let header = exr::meta::MetaData::read_from_buffered(BufReader::new(open(path)?), false)
        .map_err(|e| invalid(path, format!("not a readable OpenEXR file: {e}")))?;
    for layer in &header.headers {
        let size = layer.layer_size;
        check_size(size.x(), size.y()).map_err(|m| invalid(path, m))?;
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |size, _| ExrTexels {
                width: size.x(),
                rgb: vec![0.0; 3 * size.x() * size.y()],
            },
            |t: &mut ExrTexels, p, (r, g, b, _): (f32, f32, f32, f32)| {
                let k = 3 * (p.y() * t.width + p.x());
                if let Some(texel) = t.rgb.get_mut(k..k + 3) {
                    texel.copy_from_slice(&[r, g, b]);
                }
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| {
            invalid(
                path,
                format!("cannot read an RGB layer of the OpenEXR file: {e}"),
            )
        })?;
    let size = image.layer_data.size;
    let texels = image.layer_data.channel_data.pixels;
    Ok((size.x(), size.y(), texels.rgb))
}
