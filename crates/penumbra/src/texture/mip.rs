//! [`MipImage`]: a texture's texels in their stored precision with their MIP pyramid, and
//! the lookups: one texel, bilinear within a level, trilinear between levels.

mod build;
#[cfg(test)]
mod tests;

use super::footprint::Footprint;
use super::texel::{Code, Decode};
use super::{ColorSpace, Wraps};
use crate::error::{Error, Result};
use crate::math::{Vec2, Vec4};
use std::fmt;

/// The most texels a texture may have along either side, from a file or from memory.
pub const MAX_SIDE: u32 = 32768;

/// What the errors of the constructors from memory name as the texels' source.
const IN_MEMORY: &str = "texels in memory";

/// One level of a pyramid: `width` x `height` texels, rows from the top of the image.
struct Level<T> {
    width: u32,
    height: u32,
    /// `width` and `height` as f32, so that a lookup converts nothing.
    width_f: f32,
    height_f: f32,
    texels: Box<[T]>,
}

impl<T> Level<T> {
    fn new(width: u32, height: u32, texels: Box<[T]>) -> Self {
        Level {
            width,
            height,
            width_f: width as f32,
            height_f: height as f32,
            texels,
        }
    }
}

/// The levels of one precision with the tables that decode them.
struct Pyramid<T> {
    levels: Vec<Level<T>>,
    channels: usize,
    decode: Decode,
}

impl<T: Code> Pyramid<T> {
    fn new(width: u32, height: u32, channels: usize, texels: Box<[T]>, space: ColorSpace) -> Self {
        Pyramid {
            levels: build::levels(width, height, channels, texels, space),
            channels,
            decode: T::decode(space),
        }
    }

    #[inline]
    fn level(&self, level: usize) -> &Level<T> {
        &self.levels[level.min(self.levels.len() - 1)]
    }

    #[inline]
    fn at(&self, level: &Level<T>, x: usize, y: usize) -> Vec4 {
        let start = (y * level.width as usize + x) * self.channels;
        self.decode.rgba(&level.texels, start, self.channels)
    }

    fn texel(&self, level: usize, x: i64, y: i64, wrap: Wraps) -> Vec4 {
        let l = self.level(level);
        self.at(l, wrap.u.index(x, l.width), wrap.v.index(y, l.height))
    }

    #[inline]
    fn bilinear(&self, level: usize, uv: Vec2, wrap: Wraps) -> Vec4 {
        let l = self.level(level);
        let (x0, x1, fx) = wrap.u.linear_taps(uv.x, l.width, l.width_f);
        // Rows count from the top of the image, v from its bottom.
        let (y0, y1, fy) = wrap.v.linear_taps(1.0 - uv.y, l.height, l.height_f);
        let top = self.at(l, x0, y0).lerp(self.at(l, x1, y0), fx);
        let bottom = self.at(l, x0, y1).lerp(self.at(l, x1, y1), fx);
        top.lerp(bottom, fy)
    }

    fn memory_bytes(&self) -> usize {
        let texels: usize = self.levels.iter().map(|l| l.texels.len()).sum();
        texels * std::mem::size_of::<T>() + self.levels.capacity() * std::mem::size_of::<Level<T>>()
    }
}

/// The stored codes of one level ([`MipImage::level_codes`]), in the file's precision.
#[derive(Clone, Copy, Debug)]
pub enum LevelCodes<'a> {
    /// 8-bit codes.
    U8(&'a [u8]),
    /// 16-bit codes.
    U16(&'a [u16]),
}

/// The pyramid in its file's precision.
enum Texels {
    U8(Pyramid<u8>),
    U16(Pyramid<u16>),
}

/// Calls `$body` with `$p` bound to the pyramid, whichever its precision.
macro_rules! with_pyramid {
    ($texels:expr, $p:ident => $body:expr) => {
        match $texels {
            Texels::U8($p) => $body,
            Texels::U16($p) => $body,
        }
    };
}

/// A texture image with its MIP pyramid, texels kept in their file's precision (u8 or u16,
/// one to four channels) and decoded to linear RGBA at lookup (see the [module
/// docs](super) for the conventions).
///
/// Immutable once built; shared between textures as `Arc<MipImage>` (see
/// [`super::TextureCache`]).
pub struct MipImage {
    texels: Texels,
    space: ColorSpace,
    /// 0.5 log2(width * height): the level, in texels, of a footprint one uv unit wide.
    log2_size: f32,
}

impl MipImage {
    /// An image from 8-bit texels: `width` x `height` texels of `channels` (1 grey, 2 grey and
    /// alpha, 3 RGB, 4 RGBA) codes each, row by row from the top of the image.
    ///
    /// Refused (with [`Error::Texture`]) if a side is 0 or above [`MAX_SIDE`], `channels` is
    /// not 1 to 4, or `data` does not hold exactly the texels.
    pub fn from_u8(
        width: u32,
        height: u32,
        channels: usize,
        data: Vec<u8>,
        space: ColorSpace,
    ) -> Result<MipImage> {
        Self::from_decoded_u8(width, height, channels, data, space, IN_MEMORY)
    }

    /// An image from 16-bit texels, as [`MipImage::from_u8`].
    pub fn from_u16(
        width: u32,
        height: u32,
        channels: usize,
        data: Vec<u16>,
        space: ColorSpace,
    ) -> Result<MipImage> {
        Self::from_decoded_u16(width, height, channels, data, space, IN_MEMORY)
    }

    /// [`MipImage::from_u8`] for a decoder: errors name `source`.
    pub(super) fn from_decoded_u8(
        width: u32,
        height: u32,
        channels: usize,
        data: Vec<u8>,
        space: ColorSpace,
        source: &str,
    ) -> Result<MipImage> {
        Self::from_codes(width, height, channels, data, space, source)
            .map(|p| Self::new(Texels::U8(p), space))
    }

    /// [`MipImage::from_u16`] for a decoder: errors name `source`.
    pub(super) fn from_decoded_u16(
        width: u32,
        height: u32,
        channels: usize,
        data: Vec<u16>,
        space: ColorSpace,
        source: &str,
    ) -> Result<MipImage> {
        Self::from_codes(width, height, channels, data, space, source)
            .map(|p| Self::new(Texels::U16(p), space))
    }

    fn from_codes<T: Code>(
        width: u32,
        height: u32,
        channels: usize,
        data: Vec<T>,
        space: ColorSpace,
        source: &str,
    ) -> Result<Pyramid<T>> {
        let refuse = |message: String| Error::Texture {
            path: source.to_string(),
            message,
        };
        check_size(width, height).map_err(refuse)?;
        if !(1..=4).contains(&channels) {
            return Err(refuse(format!(
                "{channels} channels per texel (1 to 4 expected)"
            )));
        }
        let expected = width as usize * height as usize * channels;
        if data.len() != expected {
            return Err(refuse(format!(
                "{} values for {width} x {height} texels of {channels} channels ({expected} expected)",
                data.len()
            )));
        }
        Ok(Pyramid::new(
            width,
            height,
            channels,
            data.into_boxed_slice(),
            space,
        ))
    }

    fn new(texels: Texels, space: ColorSpace) -> Self {
        let (w, h) = with_pyramid!(&texels, p => (p.levels[0].width, p.levels[0].height));
        MipImage {
            texels,
            space,
            log2_size: (0.5 * (w as f64 * h as f64).log2()) as f32,
        }
    }

    /// Width of level 0 in texels.
    pub fn width(&self) -> u32 {
        self.level_size(0).0
    }

    /// Height of level 0 in texels.
    pub fn height(&self) -> u32 {
        self.level_size(0).1
    }

    /// The size of `level` in texels (the last level's for a level beyond it).
    pub fn level_size(&self, level: usize) -> (u32, u32) {
        with_pyramid!(&self.texels, p => {
            let l = p.level(level);
            (l.width, l.height)
        })
    }

    /// The number of levels, from the full image down to 1x1.
    pub fn levels(&self) -> usize {
        with_pyramid!(&self.texels, p => p.levels.len())
    }

    /// Channels per texel as stored: 1 grey, 2 grey and alpha, 3 RGB, 4 RGBA.
    pub fn channels(&self) -> usize {
        with_pyramid!(&self.texels, p => p.channels)
    }

    /// Bits per stored channel: 8 or 16.
    pub fn bits_per_channel(&self) -> u32 {
        match self.texels {
            Texels::U8(_) => 8,
            Texels::U16(_) => 16,
        }
    }

    /// How the colour channels are decoded.
    pub fn color_space(&self) -> ColorSpace {
        self.space
    }

    /// The stored codes of `level` (clamped to the last), row by row from the top, the
    /// channels of a texel together: what a renderer elsewhere (the GPU backend) uploads to
    /// decode them as [`MipImage::decode_table`] says, with the same values as these lookups.
    pub fn level_codes(&self, level: usize) -> LevelCodes<'_> {
        match &self.texels {
            Texels::U8(p) => LevelCodes::U8(&p.level(level).texels),
            Texels::U16(p) => LevelCodes::U16(&p.level(level).texels),
        }
    }

    /// The table that turns a stored code into its linear value: index it by the code. The
    /// alpha channel's (`alpha`) is linear whatever the colour space; the colour channels'
    /// follows it.
    pub fn decode_table(&self, alpha: bool) -> &'static [f32] {
        let decode = with_pyramid!(&self.texels, p => p.decode);
        decode.table(alpha)
    }

    /// Texel (`x`, `y`) of `level` (clamped to the last) as linear RGBA, `x` from the left,
    /// `y` from the top row, each wrapped into the level by `wrap`. The exact accessor; the
    /// filtered lookups below are the fast ones.
    pub fn texel(&self, level: usize, x: i64, y: i64, wrap: impl Into<Wraps>) -> Vec4 {
        let wrap = wrap.into();
        with_pyramid!(&self.texels, p => p.texel(level, x, y, wrap))
    }

    /// Bilinear lookup at `uv` in `level` (clamped to the last), between the centres of the
    /// four nearest texels: texel (i, j)'s centre is at ((i + 0.5) / w, 1 - (j + 0.5) / h).
    #[inline]
    pub fn bilinear(&self, level: usize, uv: Vec2, wrap: impl Into<Wraps>) -> Vec4 {
        let wrap = wrap.into();
        with_pyramid!(&self.texels, p => p.bilinear(level, uv, wrap))
    }

    /// Trilinear lookup at `uv`: bilinear in the two levels around `lod` (a level, in
    /// texels: 0 the full image, 1 the half, and fractions between), blended by its
    /// fraction. `lod` at or below 0 (or NaN) reads level 0, beyond the last level the last.
    #[inline]
    pub fn trilinear(&self, uv: Vec2, wrap: impl Into<Wraps>, lod: f32) -> Vec4 {
        let wrap = wrap.into();
        with_pyramid!(&self.texels, p => {
            let last = p.levels.len() - 1;
            if !(lod > 0.0) {
                return p.bilinear(0, uv, wrap);
            }
            if lod >= last as f32 {
                return p.bilinear(last, uv, wrap);
            }
            let below = crate::math::floor(lod);
            let fraction = lod - below;
            let level = below as usize;
            let fine = p.bilinear(level, uv, wrap);
            if fraction == 0.0 {
                return fine;
            }
            fine.lerp(p.bilinear(level + 1, uv, wrap), fraction)
        })
    }

    /// The level at which `footprint` reads this image: its log2 width in uv units plus
    /// 0.5 log2(width * height), i.e. measured in texels of the geometric mean of the sides.
    /// Negative infinity for [`Footprint::POINT`] (level 0).
    #[inline]
    pub fn lod(&self, footprint: Footprint) -> f32 {
        footprint.log2_uv_width + self.log2_size
    }

    /// Heap and inline bytes of the texels of every level and their bookkeeping (the shared
    /// decoding tables are not counted).
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + with_pyramid!(&self.texels, p => p.memory_bytes())
    }
}

impl fmt::Debug for MipImage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("MipImage")
            .field("width", &self.width())
            .field("height", &self.height())
            .field("channels", &self.channels())
            .field("bits_per_channel", &self.bits_per_channel())
            .field("color_space", &self.space)
            .field("levels", &self.levels())
            .finish()
    }
}

/// Why a `width` x `height` image cannot be a texture, if it cannot.
pub(super) fn check_size(width: u32, height: u32) -> std::result::Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!("{width} x {height} texels: the image is empty"));
    }
    if width > MAX_SIDE || height > MAX_SIDE {
        return Err(format!(
            "{width} x {height} texels: larger than the texture limit of {MAX_SIDE} per side"
        ));
    }
    Ok(())
}
