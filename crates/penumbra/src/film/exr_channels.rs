//! Named-channel images and their OpenEXR files: the beauty beside arbitrary output variables
//! (AOVs), each channel a plane of 32-bit float or 32-bit unsigned integer samples.
//!
//! Channel names follow the layer convention of OpenEXR and of issue 29: the beauty is `R`,
//! `G`, `B`; other layers prefix their channels, `albedo.R/G/B`, `normal.X/Y/Z`, `depth.Z`,
//! `position.X/Y/Z`, `raw.R/G/B` (the beauty before denoising); ids are UINT channels.
//!
//! Written as one uncompressed scanline part, like the beauty alone ([`super::exr`], which
//! goes through this writer): the fastest to write, read by every EXR reader, its size fixed
//! by the image (`4 * width` bytes per channel and row, plus 8 per row and 8 per offset). ZIP
//! would roughly halve float channels and shrink id channels far more, at several times the
//! write time; a file meant to be kept can be recompressed by any EXR tool. The file's channels
//! are sorted by name, as EXR requires; a [`ChannelImage`] read back lists them in that order.
//!
//! The reader takes any single-part flat file: any channel names, HALF (widened to f32
//! exactly), FLOAT and UINT samples, any compression and scanline or tiled blocks (the largest
//! level of a mip map), the data window's size as the image's size. Multi-part and deep files,
//! subsampled channels and truncated or corrupt files are errors.

use super::OutputFile;
use crate::error::{Error, Result};
use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, WritableImage,
};
use std::io::Cursor;
use std::path::Path;

/// The channel names of a three-channel layer: `R, G, B` for the beauty (`layer` empty),
/// `layer.R, layer.G, layer.B` otherwise; `suffixes` picks the letters (`["X", "Y", "Z"]` for
/// normals and positions).
pub fn layer_channel_names(layer: &str, suffixes: [&str; 3]) -> [String; 3] {
    suffixes.map(|s| {
        if layer.is_empty() {
            s.to_string()
        } else {
            format!("{layer}.{s}")
        }
    })
}

/// The letters of colour layers (beauty, albedo, raw).
pub const RGB: [&str; 3] = ["R", "G", "B"];
/// The letters of vector layers (normal, position).
pub const XYZ: [&str; 3] = ["X", "Y", "Z"];

/// One channel's samples, `width * height` of them, row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub enum ChannelSamples {
    /// FLOAT samples (HALF samples read from a file are widened to these).
    F32(Vec<f32>),
    /// UINT samples (ids, sample counts), kept exact.
    U32(Vec<u32>),
}

impl ChannelSamples {
    /// The number of samples.
    pub fn len(&self) -> usize {
        match self {
            ChannelSamples::F32(v) => v.len(),
            ChannelSamples::U32(v) => v.len(),
        }
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A named channel of a [`ChannelImage`].
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The channel's full name, layer prefix included (`albedo.R`).
    pub name: String,
    /// Its samples.
    pub samples: ChannelSamples,
}

/// An image of named channels, each a full-resolution plane.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The channels, in the order they were added (or, read from a file, sorted by name).
    pub channels: Vec<Channel>,
}

impl ChannelImage {
    /// An image of `width x height` pixels with no channels yet.
    pub fn new(width: u32, height: u32) -> Self {
        ChannelImage {
            width,
            height,
            channels: Vec::new(),
        }
    }

    /// The number of samples each channel holds.
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Adds a channel; an error if the name is empty, not ASCII, already taken, or the sample
    /// count is not the image's pixel count.
    pub fn push(&mut self, name: &str, samples: ChannelSamples) -> std::result::Result<(), String> {
        if name.is_empty() || !name.bytes().all(|b| b.is_ascii_graphic()) {
            return Err(format!(
                "channel name {name:?}: EXR channel names here are printable ASCII"
            ));
        }
        if self.channel(name).is_some() {
            return Err(format!("channel {name} given twice"));
        }
        if samples.len() != self.pixel_count() {
            return Err(format!(
                "channel {name}: {} samples for an image of {}x{}",
                samples.len(),
                self.width,
                self.height
            ));
        }
        self.channels.push(Channel {
            name: name.to_string(),
            samples,
        });
        Ok(())
    }

    /// Adds the three channels of `layer` (see [`layer_channel_names`]) from `interleaved`
    /// samples, three per pixel.
    pub fn push_layer(
        &mut self,
        layer: &str,
        suffixes: [&str; 3],
        interleaved: &[f32],
    ) -> std::result::Result<(), String> {
        if interleaved.len() != 3 * self.pixel_count() {
            return Err(format!(
                "layer {layer:?}: {} values for 3 channels of {}x{} pixels",
                interleaved.len(),
                self.width,
                self.height
            ));
        }
        for (c, name) in layer_channel_names(layer, suffixes).iter().enumerate() {
            let plane = interleaved.iter().skip(c).step_by(3).copied().collect();
            self.push(name, ChannelSamples::F32(plane))?;
        }
        Ok(())
    }

    /// The channel called `name`, if there is one.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// Whether the image has a channel of `layer` under either letter set, [`RGB`] or [`XYZ`].
    pub fn has_layer(&self, layer: &str) -> bool {
        [RGB, XYZ].iter().any(|&suffixes| {
            layer_channel_names(layer, suffixes)
                .iter()
                .any(|n| self.channel(n).is_some())
        })
    }

    /// The three float channels of `layer`, interleaved three per pixel: `layer.R/G/B` or,
    /// failing that, `layer.X/Y/Z` (bare `R, G, B` for the beauty, `layer` empty). An error,
    /// naming the channels the image has, where neither set is complete or one is UINT.
    pub fn layer_interleaved(&self, layer: &str) -> std::result::Result<Vec<f32>, String> {
        for suffixes in [RGB, XYZ] {
            let names = layer_channel_names(layer, suffixes);
            let found: Vec<&Channel> = names.iter().filter_map(|n| self.channel(n)).collect();
            if found.len() != 3 {
                continue;
            }
            let mut out = vec![0.0; 3 * self.pixel_count()];
            for (c, channel) in found.iter().enumerate() {
                let ChannelSamples::F32(plane) = &channel.samples else {
                    return Err(format!(
                        "channel {} holds integers, not colours or vectors",
                        channel.name
                    ));
                };
                for (o, &v) in out.iter_mut().skip(c).step_by(3).zip(plane) {
                    *o = v;
                }
            }
            return Ok(out);
        }
        let [r, g, b] = layer_channel_names(layer, RGB);
        let [x, y, z] = layer_channel_names(layer, XYZ);
        Err(format!(
            "no layer {layer:?}: wanted channels {r}, {g}, {b} or {x}, {y}, {z}; the image has {}",
            self.channel_names()
        ))
    }

    /// The channel names, comma-separated (`none` for no channels), for messages.
    pub fn channel_names(&self) -> String {
        if self.channels.is_empty() {
            return "none".to_string();
        }
        let names: Vec<&str> = self.channels.iter().map(|c| c.name.as_str()).collect();
        names.join(", ")
    }

    /// The bytes of an uncompressed single-part scanline OpenEXR file holding every channel;
    /// an image with no pixels or no channels, one too large for EXR's 32-bit coordinates, or
    /// a channel of the wrong sample count gives an error message.
    pub fn to_exr(&self) -> std::result::Result<Vec<u8>, String> {
        let (w, h) = (self.width as usize, self.height as usize);
        if w == 0 || h == 0 {
            return Err(format!("an image of {w}x{h} pixels has nothing to write"));
        }
        // The data window's corners and the chunk count are 32-bit signed.
        if self.width > i32::MAX as u32 || self.height > i32::MAX as u32 {
            return Err(format!("{w}x{h} is too large for EXR"));
        }
        if self.channels.is_empty() {
            return Err("an image with no channels has nothing to write".to_string());
        }
        let mut list = smallvec_of_channels(self.channels.len());
        for channel in &self.channels {
            if channel.samples.len() != w * h {
                return Err(format!(
                    "channel {}: {} samples for an image of {w}x{h}",
                    channel.name,
                    channel.samples.len()
                ));
            }
            let name = exr::prelude::Text::new_or_none(&channel.name)
                .ok_or_else(|| format!("channel name {:?} is not EXR text", channel.name))?;
            let samples = match &channel.samples {
                ChannelSamples::F32(v) => FlatSamples::F32(v.clone()),
                ChannelSamples::U32(v) => FlatSamples::U32(v.clone()),
            };
            list.push(AnyChannel::new(name, samples));
        }
        // The crate sorts the channels by name and writes the required header attributes:
        // channels, compression, dataWindow, displayWindow (the same), lineOrder (increasing
        // y), pixelAspectRatio 1, screenWindowCenter (0, 0) and screenWindowWidth 1.
        let layer = Layer::new(
            (w, h),
            LayerAttributes::default(),
            Encoding::UNCOMPRESSED,
            AnyChannels::sort(list),
        );
        let mut bytes = Cursor::new(Vec::with_capacity(exr_size(w, h, self.channels.len())));
        exr::prelude::Image::from_layer(layer)
            .write()
            .non_parallel()
            .to_buffered(&mut bytes)
            .map_err(|e| e.to_string())?;
        Ok(bytes.into_inner())
    }

    /// The image in EXR `bytes` (see the module's notes for what is read); an error message
    /// says what is wrong with the file.
    pub fn from_exr(bytes: &[u8]) -> std::result::Result<ChannelImage, String> {
        use exr::prelude::ReadChannels as _;
        use exr::prelude::ReadLayers as _;
        let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), true)
            .map_err(|e| format!("not a readable OpenEXR file: {e}"))?;
        let parts = meta.headers.len();
        if parts != 1 {
            return Err(format!(
                "{parts} parts: penumbra reads single-part EXR files"
            ));
        }
        let header = &meta.headers[0];
        if header.deep {
            return Err("deep data: penumbra reads flat EXR images only".to_string());
        }
        if let Some(c) = header
            .channels
            .list
            .iter()
            .find(|c| c.sampling.x() != 1 || c.sampling.y() != 1)
        {
            return Err(format!(
                "channel {} is subsampled ({}x{}): penumbra reads full-resolution channels only",
                c.name,
                c.sampling.x(),
                c.sampling.y()
            ));
        }
        // Pedantic: a truncated or corrupt file is an error rather than blank pixels.
        let image = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .non_parallel()
            .pedantic()
            .from_buffered(Cursor::new(bytes))
            .map_err(|e| format!("cannot read the EXR file: {e}"))?;
        let layer = image.layer_data;
        let (w, h) = (layer.size.x(), layer.size.y());
        let (Ok(width), Ok(height)) = (u32::try_from(w), u32::try_from(h)) else {
            return Err(format!("{w}x{h} is too large"));
        };
        let mut out = ChannelImage::new(width, height);
        for channel in layer.channel_data.list {
            let samples = match channel.sample_data {
                FlatSamples::F16(v) => ChannelSamples::F32(v.iter().map(|h| h.to_f32()).collect()),
                FlatSamples::F32(v) => ChannelSamples::F32(v),
                FlatSamples::U32(v) => ChannelSamples::U32(v),
            };
            out.push(&channel.name.to_string(), samples)?;
        }
        Ok(out)
    }

    /// Reads the EXR file at `path`; errors name the file.
    pub fn read_exr(path: &Path) -> Result<ChannelImage> {
        let bytes = std::fs::read(path).map_err(|source| Error::Read {
            path: path.display().to_string(),
            source,
        })?;
        ChannelImage::from_exr(&bytes).map_err(|message| Error::ImageRead {
            path: path.display().to_string(),
            message,
        })
    }
}

/// An empty channel list with room for `n` channels.
fn smallvec_of_channels(n: usize) -> exr::prelude::SmallVec<[AnyChannel<FlatSamples>; 4]> {
    exr::prelude::SmallVec::with_capacity(n)
}

/// The pixel part of an uncompressed EXR file's size for `channels` 4-byte channels, plus room
/// for its header.
fn exr_size(w: usize, h: usize, channels: usize) -> usize {
    h.saturating_mul(16 + 4 * channels * w)
        .saturating_add(256 + 32 * channels)
}

impl OutputFile {
    /// Writes `image`'s channels as an uncompressed OpenEXR file and moves it into place.
    pub fn write_channel_exr(self, image: &ChannelImage) -> Result<()> {
        let bytes = image
            .to_exr()
            .map_err(|message| self.encode_error(message))?;
        self.write_bytes(&bytes)
    }

    /// The error for an image that cannot be encoded into this file.
    pub(super) fn encode_error(&self, message: String) -> Error {
        Error::Image {
            path: self.path().display().to_string(),
            message,
        }
    }
}

#[cfg(test)]
#[path = "exr_channels_tests.rs"]
mod tests;
