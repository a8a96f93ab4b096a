//! Arbitrary output variables (AOVs): images beside the beauty that describe what each pixel
//! sees rather than how bright it is, for denoisers (albedo and normal), compositing (depth,
//! position, ids) and judging noise (samples, variance).
//!
//! They are made from the same camera samples as the beauty (the same rays, the same filter
//! weights, summed in the same order), by a separate walk from each camera ray
//! ([`features`]): the path tracer's wavefronts and lanes run exactly as without AOVs, and a
//! render that asks for none does none of this work and allocates none of its buffers.
//! What each one holds is defined on [`Aov`]; `docs/aovs.md` has the table.

pub mod channels;
pub mod features;
pub mod files;
pub mod image;
pub mod sums;

pub use features::{sample_features, Features};
pub use image::{AovImage, AovPlane, PlaneData};
pub use sums::{AovSums, PixelSums};

/// One arbitrary output variable; a closed set, in the order they are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Aov {
    /// Reflectance of the first surface that is not perfectly specular, seen through perfect
    /// mirrors and smooth glass (OIDN's albedo feature), in [0, 1]; filtered like the beauty.
    Albedo,
    /// World-space unit shading normal of the first surface that is not perfectly specular
    /// (the same surface as the albedo's), as the surface defines it (a sphere's outward
    /// normal, a triangle's counter-clockwise side, normal and bump maps applied), not turned
    /// toward the camera; 0 for samples that reach no such surface; filtered like the beauty.
    Normal,
    /// Distance along the camera ray to its first hit, from the ray's origin; the mean over
    /// the samples that hit something (weighted by their filter weights), +infinity where
    /// none did.
    Depth,
    /// World position of the camera ray's first hit; the mean over the samples that hit, 0
    /// where none did.
    Position,
    /// Index of the first hit's object in the built scene (from the pixel's first sample;
    /// `u32::MAX` on a miss).
    Object,
    /// Index of the first hit's material in the built scene (from the first sample).
    Material,
    /// Index of the first hit's primitive within its object (from the first sample).
    Primitive,
    /// Samples taken in the pixel.
    Samples,
    /// Variance of the pixel's beauty mean, per channel: `(sum x^2 - (sum x)^2 / N) /
    /// (N (N - 1))` over the N weighted samples `x` (0 for N < 2).
    Variance,
}

impl Aov {
    /// Every AOV, in the order they are written.
    pub const ALL: [Aov; 9] = [
        Aov::Albedo,
        Aov::Normal,
        Aov::Depth,
        Aov::Position,
        Aov::Object,
        Aov::Material,
        Aov::Primitive,
        Aov::Samples,
        Aov::Variance,
    ];

    /// The name the command line and Python take, and the EXR layer's name.
    pub fn name(self) -> &'static str {
        match self {
            Aov::Albedo => "albedo",
            Aov::Normal => "normal",
            Aov::Depth => "depth",
            Aov::Position => "position",
            Aov::Object => "object",
            Aov::Material => "material",
            Aov::Primitive => "primitive",
            Aov::Samples => "samples",
            Aov::Variance => "variance",
        }
    }

    /// The AOV called `name`.
    pub fn from_name(name: &str) -> Option<Aov> {
        Aov::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Whether the AOV is an id, taken from each pixel's first sample, not filtered.
    pub fn is_id(self) -> bool {
        matches!(self, Aov::Object | Aov::Material | Aov::Primitive)
    }

    fn bit(self) -> u16 {
        1 << self as u16
    }
}

/// A set of AOVs (empty: none, the default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct AovSet(u16);

impl AovSet {
    /// No AOVs.
    pub const NONE: AovSet = AovSet(0);

    /// The set of `aovs`.
    pub fn of(aovs: &[Aov]) -> AovSet {
        AovSet(aovs.iter().fold(0, |bits, a| bits | a.bit()))
    }

    /// Parses names separated by commas (`albedo,normal,depth`); an unknown or repeated name is
    /// refused with a message listing the known ones.
    pub fn parse(text: &str) -> Result<AovSet, String> {
        AovSet::from_names(text.split(',').map(str::trim))
    }

    /// The set of the AOVs named, refusing unknown, empty and repeated names.
    pub fn from_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<AovSet, String> {
        let mut set = AovSet::NONE;
        for name in names {
            let Some(aov) = Aov::from_name(name) else {
                return Err(format!(
                    "unknown AOV `{name}` (known: {})",
                    AovSet::known_names()
                ));
            };
            if set.contains(aov) {
                return Err(format!("AOV `{name}` is named twice"));
            }
            set.0 |= aov.bit();
        }
        Ok(set)
    }

    /// The known names, separated by commas.
    pub fn known_names() -> String {
        Aov::ALL.map(Aov::name).join(", ")
    }

    /// Whether no AOV is asked for.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether `aov` is in the set.
    pub fn contains(self, aov: Aov) -> bool {
        self.0 & aov.bit() != 0
    }

    /// The AOVs in the set, in [`Aov::ALL`]'s order.
    pub fn iter(self) -> impl Iterator<Item = Aov> {
        Aov::ALL.into_iter().filter(move |a| self.contains(*a))
    }

    /// Whether any id AOV is in the set.
    pub fn has_ids(self) -> bool {
        self.iter().any(Aov::is_id)
    }

    /// The set's bits (for checkpoints).
    pub fn bits(self) -> u16 {
        self.0
    }

    /// The set of `bits`, `None` if a bit names no AOV.
    pub fn from_bits(bits: u16) -> Option<AovSet> {
        (bits >> Aov::ALL.len() == 0).then_some(AovSet(bits))
    }

    /// The names in the set, separated by commas (`none` when empty).
    pub fn names(self) -> String {
        match self.is_empty() {
            true => "none".to_string(),
            false => self.iter().map(Aov::name).collect::<Vec<_>>().join(","),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_unknown_ones_are_refused_with_the_list() {
        let s = AovSet::parse("albedo, depth,object").unwrap();
        assert_eq!(
            s.iter().collect::<Vec<_>>(),
            [Aov::Albedo, Aov::Depth, Aov::Object]
        );
        assert!(s.has_ids() && !AovSet::of(&[Aov::Depth]).has_ids());
        assert_eq!(AovSet::from_bits(s.bits()), Some(s));
        assert_eq!(AovSet::from_bits(1 << 9), None);
        let e = AovSet::parse("albedo,colour").unwrap_err();
        assert!(
            e.contains("unknown AOV `colour`") && e.contains("albedo, normal, depth"),
            "{e}"
        );
        assert!(AovSet::parse("").unwrap_err().contains("unknown AOV ``"));
        assert!(AovSet::parse("depth,depth").unwrap_err().contains("twice"));
        for a in Aov::ALL {
            assert_eq!(Aov::from_name(a.name()), Some(a));
        }
    }
}
