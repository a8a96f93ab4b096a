//! Textures: images with MIP pyramids, a procedural checkerboard, and the ray-cone
//! footprints that choose how widely a lookup filters.
//!
//! # Texture coordinates
//!
//! uv (0, 0) is the image's bottom-left corner, u runs to the right and v up (OBJ `vt`), so
//! v maps to row (1 - v) height counted from the top row of the file. Texel (i, j), column i
//! from the left and row j from the top, covers [i / w, (i + 1) / w) x (1 - (j + 1) / h,
//! 1 - j / h] and has its centre at ((i + 0.5) / w, 1 - (j + 0.5) / h). Outside [0, 1] the
//! [`Wrap`] mode decides: repeat, mirrored repeat (period 2) or clamp to the edge. An image
//! texture first maps uv by its MTL `-s` / `-o` transform: uv' = uv scale + offset.
//!
//! # Colour spaces
//!
//! Lookups return linear RGB and alpha. Texels are stored in the file's precision (8 or 16
//! bits, 1 to 4 channels) and decoded per lookup through tables: colour channels of an
//! [`ColorSpace::Srgb`] texture through the sRGB transfer function, everything else (alpha,
//! and all channels of [`ColorSpace::Linear`] data such as roughness or normal maps) only
//! scaled to [0, 1]. Grey reads as (g, g, g, 1), grey and alpha as (g, g, g, a), RGB with
//! alpha 1.
//!
//! # Filtering and footprints
//!
//! Within a level, lookups are bilinear between texel centres. Each level halves the sides
//! of the one above (rounding down, never below one texel) down to 1x1, box-filtered in
//! linear space over each new texel's exact footprint, so odd sizes keep every row's and
//! column's weight (see `mip/build.rs`).
//!
//! A lookup's [`Footprint`] is the width of the surface area it stands for, in uv units, as
//! a log2: a ray cone's width at the hit, stretched by 1 / |cos| onto the surface and scaled
//! by the surface's uv per world length ([`footprint`]). An image reads at level
//! `lod = log2_uv_width + 0.5 log2(w h)`, the footprint in texels of the geometric mean of
//! its sides, trilinearly between the two levels around it; [`Footprint::POINT`] reads
//! level 0 (MIP mapping off). The filter is isotropic: a footprint stretched along one axis
//! (a grazing view) blurs along both.

mod cache;
mod checker;
mod decode;
pub mod footprint;
mod mip;
mod texel;
mod uv_transform;
mod wrap;

pub use cache::TextureCache;
pub use checker::Checkerboard;
pub use decode::MAX_DECODE_BYTES;
pub use footprint::{Footprint, RayCone};
pub use mip::{LevelCodes, MipImage, MAX_SIDE};
pub use texel::{linear_to_srgb, srgb_to_linear, ColorSpace};
pub use uv_transform::UvTransform;
pub use wrap::{Wrap, Wraps};

use crate::math::{Vec2, Vec4};
use std::fmt;
use std::sync::Arc;

/// A name that [`ColorSpace`] or [`Wrap`] does not know, for the parsers' messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// What was being named (`colour space`, `wrap mode`).
    pub what: &'static str,
    /// The name as given.
    pub name: String,
    /// The names accepted.
    pub expected: &'static str,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} `{}` (expected {})",
            self.what, self.name, self.expected
        )
    }
}

impl std::error::Error for UnknownName {}

/// A texture: a closed set, evaluated by a match rather than through a trait object, so each
/// lookup inlines.
#[derive(Clone, Debug)]
pub enum Texture {
    /// An image, shared with the other textures that use it.
    Image {
        /// The texels and their pyramid.
        image: Arc<MipImage>,
        /// Where coordinates outside [0, 1] read, per axis.
        wrap: Wraps,
        /// The map of uv before the lookup (MTL `-s`/`-o`, glTF `KHR_texture_transform`).
        transform: UvTransform,
        /// Multiplies the linear texels, channel by channel (glTF's factors; ones elsewhere).
        factor: Vec4,
    },
    /// A procedural checkerboard.
    Checkerboard(Checkerboard),
}

impl Texture {
    /// An image texture with wrap `wrap` and no uv transform.
    pub fn image(image: Arc<MipImage>, wrap: Wrap) -> Texture {
        Texture::Image {
            image,
            wrap: wrap.into(),
            transform: UvTransform::IDENTITY,
            factor: Vec4::ONE,
        }
    }

    /// The texture's linear RGB and alpha at `uv`, filtered over `footprint` (in the
    /// surface's uv units, before any uv transform of the texture's own).
    #[inline]
    pub fn eval(&self, uv: Vec2, footprint: Footprint) -> Vec4 {
        match self {
            Texture::Image {
                image,
                wrap,
                transform,
                factor,
            } => {
                let lod = if footprint.is_point() {
                    f32::NEG_INFINITY
                } else {
                    // The transform scales lengths in uv by the geometric mean of its axes.
                    image.lod(footprint) + transform.log2_length_scale()
                };
                image.trilinear(transform.apply(uv), *wrap, lod) * *factor
            }
            Texture::Checkerboard(board) => board.eval(uv, footprint),
        }
    }

    /// Whether the texture has an alpha channel of its own (grey + alpha or RGBA images).
    pub fn has_alpha(&self) -> bool {
        match self {
            Texture::Image { image, .. } => matches!(image.channels(), 2 | 4),
            Texture::Checkerboard(_) => false,
        }
    }

    /// The size of one full-resolution texel in the surface's uv units (after the texture's
    /// uv scale); a procedural texture answers for a 1024-texel square.
    pub fn texel_size(&self) -> Vec2 {
        match self {
            Texture::Image {
                image, transform, ..
            } => {
                let size = Vec2::new(image.width() as f32, image.height() as f32);
                (size * transform.axis_scales()).recip()
            }
            Texture::Checkerboard(_) => Vec2::splat(1.0 / 1024.0),
        }
    }

    /// The bytes of the texture's data: the image's (in full, though other textures may
    /// share it; [`TextureCache::memory_bytes`] counts each image once), nothing for a
    /// procedural texture.
    pub fn memory_bytes(&self) -> usize {
        match self {
            Texture::Image { image, .. } => image.memory_bytes(),
            Texture::Checkerboard(_) => 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// 64 x 64 texels alternating 0 and 1 (linear): level 0 reads 0 or 1 at texel centres,
    /// every coarser level 0.5 rounded to 8 bits.
    fn alternating() -> Arc<MipImage> {
        let data = (0..64 * 64)
            .map(|i| if (i % 64 + i / 64) % 2 == 0 { 255 } else { 0 })
            .collect();
        Arc::new(MipImage::from_u8(64, 64, 1, data, ColorSpace::Linear).unwrap())
    }

    /// A footprint that reads `image` at `lod`.
    fn at_lod(image: &MipImage, lod: f32) -> Footprint {
        Footprint {
            log2_uv_width: lod - 0.5 * ((image.width() * image.height()) as f32).log2(),
        }
    }

    #[test]
    fn image_textures_read_the_level_of_their_footprint() {
        let image = alternating();
        let texture = Texture::image(Arc::clone(&image), Wrap::Repeat);
        let white_centre = Vec2::new(0.5 / 64.0, 1.0 - 0.5 / 64.0); // texel (0, 0)
        let grey = 128.0 / 255.0;
        assert_eq!(texture.eval(white_centre, Footprint::POINT).x, 1.0);
        let half = texture.eval(white_centre, at_lod(&image, 0.5)).x;
        assert!((half - 0.5 * (1.0 + grey)).abs() < 1e-6, "{half}");
        let coarse = texture.eval(white_centre, at_lod(&image, 3.0)).x;
        assert!((coarse - grey).abs() < 1e-6, "{coarse}");
    }

    #[test]
    fn the_uv_transform_moves_the_lookup_and_its_level() {
        let image = alternating();
        let scaled = Texture::Image {
            image: Arc::clone(&image),
            wrap: Wrap::Repeat.into(),
            transform: UvTransform::scale_offset(Vec2::splat(2.0), Vec2::new(0.25 / 64.0, 0.0)),
            factor: Vec4::ONE,
        };
        // uv' = 2 uv + offset lands on texel (1, 0)'s centre, a black one.
        let uv = Vec2::new(0.625 / 64.0, 0.5 - 0.25 / 64.0);
        assert!(scaled.eval(uv, Footprint::POINT).x.abs() < 1e-5);
        // A footprint that reads level 0 of the plain image reads level 1 through a uv scale
        // of 2.
        let footprint = at_lod(&image, 0.0);
        let white_centre = Vec2::new(0.5 / 64.0, 1.0 - 0.5 / 64.0);
        let plain = Texture::image(image, Wrap::Repeat);
        assert_eq!(plain.eval(white_centre, footprint).x, 1.0);
        let through = scaled.eval(uv, footprint).x;
        assert!((through - 128.0 / 255.0).abs() < 1e-6, "{through}");
    }

    #[test]
    fn textures_can_be_shared_between_render_threads() {
        fn shared<T: Send + Sync>() {}
        shared::<Texture>();
        shared::<TextureCache>();
    }

    #[test]
    fn checkerboards_evaluate_through_the_enum() {
        let board = Checkerboard {
            even: Vec3::ONE,
            odd: Vec3::ZERO,
            scale: Vec2::splat(2.0),
        };
        let texture = Texture::Checkerboard(board);
        let uv = Vec2::new(0.7, 0.2);
        assert_eq!(
            texture.eval(uv, Footprint::POINT),
            board.eval(uv, Footprint::POINT)
        );
        assert_eq!(texture.memory_bytes(), 0);
        assert!(Texture::image(alternating(), Wrap::Clamp).memory_bytes() > 64 * 64);
    }
}
