//! Stored texels and their decoding: the colour spaces, the sRGB transfer function, the two
//! storage precisions (u8 and u16) and the lookup tables that turn a stored code into a
//! linear value.
//!
//! Texels stay in their file's precision, 1 to 4 channels, and are decoded per lookup: a
//! table read per channel, so no texture is ever expanded to f32 RGBA (a scene of ~70
//! textures of 1-4 Mpixels would take gigabytes).

use super::UnknownName;
use crate::math::Vec4;
use std::fmt;
use std::str::FromStr;
use std::sync::OnceLock;

/// How a texture's stored colour channels map to linear values. Alpha is always linear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// sRGB-encoded colour (IEC 61966-2-1): albedo and other colour maps.
    Srgb,
    /// Values stored linearly, only scaled to [0, 1]: roughness, metallic, normal and alpha
    /// maps.
    Linear,
}

impl ColorSpace {
    /// The name the scene formats use: `srgb` or `linear`.
    pub fn name(self) -> &'static str {
        match self {
            ColorSpace::Srgb => "srgb",
            ColorSpace::Linear => "linear",
        }
    }
}

impl fmt::Display for ColorSpace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ColorSpace {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, UnknownName> {
        match s {
            "srgb" => Ok(ColorSpace::Srgb),
            "linear" => Ok(ColorSpace::Linear),
            _ => Err(UnknownName {
                what: "colour space",
                name: s.to_string(),
                expected: "srgb or linear",
            }),
        }
    }
}

/// The sRGB decoding (electro-optical) transfer function: an encoded value in [0, 1] to
/// linear, in f64 so that the tables built from it are correctly rounded to f32.
pub fn srgb_to_linear(encoded: f64) -> f64 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB encoding, the inverse of [`srgb_to_linear`]: linear in [0, 1] to encoded.
pub fn linear_to_srgb(linear: f64) -> f64 {
    if linear <= 0.0031308 {
        linear * 12.92
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// Which channels of a texel are colour (decoded by the colour space) and which alpha.
#[inline]
pub(crate) fn is_alpha(channels: usize, channel: usize) -> bool {
    (channels == 2 && channel == 1) || (channels == 4 && channel == 3)
}

/// A stored channel value: `u8` or `u16`, decoded through a table of `MAX + 1` entries.
pub(crate) trait Code: Copy + Send + Sync + 'static {
    /// The largest code, which stands for 1.0.
    const MAX: u32;

    /// The code as a table index.
    fn index(self) -> usize;

    /// The code nearest to `unit * MAX`, for `unit` clamped to [0, 1] (NaN gives 0).
    fn from_unit(unit: f32) -> Self;

    /// The decoding tables of this precision for `space`.
    fn decode(space: ColorSpace) -> Decode;

    /// The code of a linear value: through the sRGB encoding for the colour channels of an
    /// sRGB texture, scaled only for the rest.
    fn encode(linear: f32, space: ColorSpace, alpha: bool) -> Self {
        match (space, alpha) {
            (ColorSpace::Srgb, false) => {
                Self::from_unit(linear_to_srgb(linear.clamp(0.0, 1.0) as f64) as f32)
            }
            _ => Self::from_unit(linear),
        }
    }
}

#[inline]
fn round_unit(unit: f32, max: u32) -> u32 {
    // `as` saturates and sends NaN to 0: no code out of range on any input.
    (unit.clamp(0.0, 1.0) * max as f32 + 0.5) as u32
}

impl Code for u8 {
    const MAX: u32 = u8::MAX as u32;

    #[inline]
    fn index(self) -> usize {
        self as usize
    }

    fn from_unit(unit: f32) -> Self {
        round_unit(unit, <Self as Code>::MAX) as u8
    }

    fn decode(space: ColorSpace) -> Decode {
        static SRGB: OnceLock<Box<[f32]>> = OnceLock::new();
        static LINEAR: OnceLock<Box<[f32]>> = OnceLock::new();
        decode_tables::<Self>(space, &SRGB, &LINEAR)
    }
}

impl Code for u16 {
    const MAX: u32 = u16::MAX as u32;

    #[inline]
    fn index(self) -> usize {
        self as usize
    }

    fn from_unit(unit: f32) -> Self {
        round_unit(unit, <Self as Code>::MAX) as u16
    }

    fn decode(space: ColorSpace) -> Decode {
        // 256 KiB each, built on the first 16-bit texture of their space.
        static SRGB: OnceLock<Box<[f32]>> = OnceLock::new();
        static LINEAR: OnceLock<Box<[f32]>> = OnceLock::new();
        decode_tables::<Self>(space, &SRGB, &LINEAR)
    }
}

fn decode_tables<T: Code>(
    space: ColorSpace,
    srgb: &'static OnceLock<Box<[f32]>>,
    linear: &'static OnceLock<Box<[f32]>>,
) -> Decode {
    let max = T::MAX as f64;
    let linear = linear.get_or_init(|| (0..=T::MAX).map(|c| (c as f64 / max) as f32).collect());
    let colour = match space {
        ColorSpace::Linear => linear,
        ColorSpace::Srgb => srgb.get_or_init(|| {
            (0..=T::MAX)
                .map(|c| srgb_to_linear(c as f64 / max) as f32)
                .collect()
        }),
    };
    Decode {
        colour,
        alpha: linear,
    }
}

/// The tables that decode one precision in one colour space: colour channels through
/// `colour`, alpha through `alpha` (always the linear table). Both have `MAX + 1` entries,
/// so every code indexes them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Decode {
    colour: &'static [f32],
    alpha: &'static [f32],
}

impl Decode {
    /// The alpha table (`alpha`) or the colour channels'.
    pub(crate) fn table(self, alpha: bool) -> &'static [f32] {
        if alpha {
            self.alpha
        } else {
            self.colour
        }
    }

    /// Channel `channel` of a texel of `channels`, decoded to linear.
    #[inline]
    pub(crate) fn channel<T: Code>(self, code: T, channels: usize, channel: usize) -> f32 {
        if is_alpha(channels, channel) {
            self.alpha[code.index()]
        } else {
            self.colour[code.index()]
        }
    }

    /// The texel of `channels` codes that starts at `texels[start]` as linear RGBA: grey as
    /// (g, g, g, 1), grey and alpha as (g, g, g, a), RGB with alpha 1.
    #[inline]
    pub(crate) fn rgba<T: Code>(self, texels: &[T], start: usize, channels: usize) -> Vec4 {
        let colour = |k: usize| self.colour[texels[start + k].index()];
        let alpha = |k: usize| self.alpha[texels[start + k].index()];
        match channels {
            1 => {
                let g = colour(0);
                Vec4::new(g, g, g, 1.0)
            }
            2 => {
                let g = colour(0);
                Vec4::new(g, g, g, alpha(1))
            }
            3 => Vec4::new(colour(0), colour(1), colour(2), 1.0),
            _ => Vec4::new(colour(0), colour(1), colour(2), alpha(3)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sRGB decoding as the standard writes it, evaluated apart from the tables.
    fn srgb_closed_form(code: u32, max: u32) -> f64 {
        let c = code as f64 / max as f64;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    }

    #[test]
    fn srgb_table_matches_the_transfer_function_at_every_8_bit_code() {
        let d = u8::decode(ColorSpace::Srgb);
        for code in 0..=255u8 {
            let want = srgb_closed_form(code as u32, 255);
            let got = d.channel(code, 3, 0) as f64;
            assert!(
                (got - want).abs() <= want * 1e-7 + 1e-12,
                "code {code}: {got} vs {want}"
            );
        }
        assert_eq!(d.channel(0u8, 3, 0), 0.0);
        assert_eq!(d.channel(255u8, 3, 0), 1.0);
    }

    #[test]
    fn srgb_table_matches_the_transfer_function_at_16_bit_codes() {
        let d = u16::decode(ColorSpace::Srgb);
        for code in (0..=65535u32).step_by(97).chain([1, 65534, 65535]) {
            let want = srgb_closed_form(code, 65535);
            let got = d.channel(code as u16, 3, 0) as f64;
            assert!(
                (got - want).abs() <= want * 1e-7 + 1e-12,
                "{code}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn linear_tables_only_scale() {
        for code in 0..=255u8 {
            let got = u8::decode(ColorSpace::Linear).channel(code, 1, 0);
            assert!((got as f64 - code as f64 / 255.0).abs() < 1e-7);
        }
        for code in [0u16, 1, 2, 300, 32768, 65534, 65535] {
            let got = u16::decode(ColorSpace::Linear).channel(code, 1, 0);
            assert!((got as f64 - code as f64 / 65535.0).abs() < 1e-8);
        }
    }

    #[test]
    fn alpha_is_linear_in_an_srgb_texture() {
        let d = u8::decode(ColorSpace::Srgb);
        let texel = d.rgba(&[128u8, 128, 128, 128], 0, 4);
        assert!((texel.w - 128.0 / 255.0).abs() < 1e-7, "alpha {}", texel.w);
        assert!((texel.x as f64 - srgb_closed_form(128, 255)).abs() < 1e-7);
        let grey_alpha = d.rgba(&[64u8, 64], 0, 2);
        assert!((grey_alpha.w - 64.0 / 255.0).abs() < 1e-7);
        assert!((grey_alpha.x as f64 - srgb_closed_form(64, 255)).abs() < 1e-7);
    }

    #[test]
    fn channels_map_to_rgba() {
        let d = u8::decode(ColorSpace::Linear);
        let data = [51u8, 102, 153, 204];
        let f = |c: u8| c as f32 / 255.0;
        assert_eq!(d.rgba(&data, 0, 1), Vec4::new(f(51), f(51), f(51), 1.0));
        assert_eq!(d.rgba(&data, 0, 2), Vec4::new(f(51), f(51), f(51), f(102)));
        assert_eq!(d.rgba(&data, 0, 3), Vec4::new(f(51), f(102), f(153), 1.0));
        assert_eq!(
            d.rgba(&data, 0, 4),
            Vec4::new(f(51), f(102), f(153), f(204))
        );
        assert_eq!(d.rgba(&data, 1, 1), Vec4::new(f(102), f(102), f(102), 1.0));
    }

    #[test]
    fn encoding_inverts_decoding_at_every_code() {
        for space in [ColorSpace::Srgb, ColorSpace::Linear] {
            let d = u8::decode(space);
            for code in 0..=255u8 {
                let back = u8::encode(d.channel(code, 1, 0), space, false);
                assert_eq!(back, code, "{space} colour code {code}");
                assert_eq!(u8::encode(d.channel(code, 2, 1), space, true), code);
            }
            let d = u16::decode(space);
            for code in (0..=65535u32).step_by(251).map(|c| c as u16) {
                assert_eq!(u16::encode(d.channel(code, 1, 0), space, false), code);
            }
        }
    }

    #[test]
    fn codes_of_out_of_range_values_saturate() {
        assert_eq!(u8::from_unit(-1.0), 0);
        assert_eq!(u8::from_unit(2.0), 255);
        assert_eq!(u8::from_unit(f32::NAN), 0);
        assert_eq!(u16::from_unit(f32::INFINITY), 65535);
        assert_eq!(u8::encode(f32::NAN, ColorSpace::Srgb, false), 0);
    }

    #[test]
    fn names_parse_and_print() {
        for space in [ColorSpace::Srgb, ColorSpace::Linear] {
            assert_eq!(space.name().parse::<ColorSpace>(), Ok(space));
            assert_eq!(space.to_string(), space.name());
        }
        let e = "sRGB".parse::<ColorSpace>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown colour space `sRGB` (expected srgb or linear)"
        );
    }
}
