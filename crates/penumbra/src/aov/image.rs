//! The finished AOVs: named planes beside the beauty, as they are written to one EXR (each a
//! layer of channels, ids and sample counts as UINT) or to 8-bit PNGs beside the beauty's
//! (`OUT.albedo.png`, ...), each with the mapping to 8 bits that [`AovPlane::to_rgb8`] states.

use super::sums::AovSums;
use super::Aov;
use crate::film::Image;

/// A plane's values, `channels` per pixel, interleaved, row-major.
#[derive(Clone, Debug, PartialEq)]
pub enum PlaneData {
    /// 32-bit floats.
    F32(Vec<f32>),
    /// 32-bit unsigned integers (ids, sample counts).
    U32(Vec<u32>),
}

/// One AOV as an image.
#[derive(Clone, Debug, PartialEq)]
pub struct AovPlane {
    /// Which.
    pub aov: Aov,
    /// The values.
    pub data: PlaneData,
}

impl AovPlane {
    /// The EXR channel names of the plane: `albedo.R/G/B`, `normal.X/Y/Z`, `depth.Z`,
    /// `position.X/Y/Z`, `object.id`, `material.id`, `primitive.id`, `samples.N`,
    /// `variance.R/G/B`.
    pub fn channel_names(&self) -> Vec<String> {
        AovPlane::suffixes(self.aov)
            .iter()
            .map(|s| format!("{}.{s}", self.aov.name()))
            .collect()
    }

    /// The channel suffixes of `aov`'s layer.
    pub fn suffixes(aov: Aov) -> &'static [&'static str] {
        match aov {
            Aov::Albedo | Aov::Variance => &["R", "G", "B"],
            Aov::Normal | Aov::Position => &["X", "Y", "Z"],
            Aov::Depth => &["Z"],
            Aov::Object | Aov::Material | Aov::Primitive => &["id"],
            Aov::Samples => &["N"],
        }
    }

    /// Channels per pixel.
    pub fn channels(&self) -> usize {
        AovPlane::suffixes(self.aov).len()
    }

    /// The plane as 8-bit RGB for a PNG. The mappings: albedo encoded as the beauty is
    /// (`c^(1/gamma)`, clamped); normal `n * 0.5 + 0.5`; depth `d / d_max` as grey, `d_max`
    /// the image's largest finite depth, misses white; position per axis `(p - min) / (max -
    /// min)` over the image; ids a colour hashed from the id ([`id_colour`]), misses black;
    /// samples `N / N_max` as grey; variance the standard deviation of the mean over the
    /// image's largest, per channel. All but the albedo are linear.
    pub fn to_rgb8(&self, width: u32, height: u32, gamma: f32) -> Vec<u8> {
        let image = |pixels: Vec<crate::math::Vec3>| Image {
            width,
            height,
            pixels,
        };
        let v3 = |d: &[f32]| -> Vec<crate::math::Vec3> {
            d.chunks_exact(3)
                .map(|c| crate::math::Vec3::new(c[0], c[1], c[2]))
                .collect()
        };
        let grey = |d: Vec<f32>| image(d.into_iter().map(crate::math::Vec3::splat).collect());
        match (&self.data, self.aov) {
            (PlaneData::F32(d), Aov::Albedo) => image(v3(d)).to_rgb8(gamma),
            (PlaneData::F32(d), Aov::Normal) => {
                let p = v3(d).into_iter().map(|n| n * 0.5 + 0.5).collect();
                image(p).to_rgb8(1.0)
            }
            (PlaneData::F32(d), Aov::Depth) => {
                let max = finite_max(d.iter().copied());
                grey(
                    d.iter()
                        .map(|&z| if z.is_finite() { z / max } else { 1.0 })
                        .collect(),
                )
                .to_rgb8(1.0)
            }
            (PlaneData::F32(d), Aov::Position) => {
                let p = v3(d);
                let lo = p.iter().fold(crate::math::Vec3::INFINITY, |a, &b| a.min(b));
                let hi = p
                    .iter()
                    .fold(crate::math::Vec3::NEG_INFINITY, |a, &b| a.max(b));
                let span = (hi - lo).max(crate::math::Vec3::splat(f32::MIN_POSITIVE));
                image(p.into_iter().map(|x| (x - lo) / span).collect()).to_rgb8(1.0)
            }
            (PlaneData::F32(d), Aov::Variance) => {
                let max = finite_max(d.iter().map(|v| v.sqrt()));
                image(v3(d).into_iter().map(|v| v.powf(0.5) / max).collect()).to_rgb8(1.0)
            }
            (PlaneData::U32(d), Aov::Samples) => {
                let max = d.iter().copied().max().unwrap_or(1).max(1) as f32;
                grey(d.iter().map(|&n| n as f32 / max).collect()).to_rgb8(1.0)
            }
            (PlaneData::U32(d), _) => d.iter().flat_map(|&id| id_colour(id)).collect(),
            (PlaneData::F32(_), aov) => unreachable!("{aov:?} is not a float plane"),
        }
    }
}

/// The largest finite value (1 if there is none or it is not positive).
fn finite_max(values: impl Iterator<Item = f32>) -> f32 {
    let max = values.filter(|v| v.is_finite()).fold(0.0f32, f32::max);
    if max > 0.0 {
        max
    } else {
        1.0
    }
}

/// The colour of id `id` in a PNG: the low three bytes of a 32-bit mix of `id + 1` (the
/// finaliser of MurmurHash3, which maps 0 to 0: hence the 1), black for a miss (`u32::MAX`).
pub fn id_colour(id: u32) -> [u8; 3] {
    if id == u32::MAX {
        return [0; 3];
    }
    let mut h = id + 1;
    h ^= h >> 16;
    h = h.wrapping_mul(0x85eb_ca6b);
    h ^= h >> 13;
    h = h.wrapping_mul(0xc2b2_ae35);
    h ^= h >> 16;
    let [r, g, b, _] = h.to_le_bytes();
    [r, g, b]
}

/// A render's beauty and its AOVs.
#[derive(Clone, Debug, PartialEq)]
pub struct AovImage {
    /// The beauty (what [`crate::render()`] returns).
    pub beauty: Image,
    /// The AOVs asked for, in [`Aov::ALL`]'s order.
    pub planes: Vec<AovPlane>,
}

impl AovImage {
    /// The AOVs of `sums` after `samples[p]` samples of each pixel `p`, the beauty's sums
    /// being `beauty_sums` and its mean `beauty`.
    pub fn resolve(
        beauty: Image,
        beauty_sums: &[[f64; 3]],
        sums: &AovSums,
        samples: &[u32],
    ) -> AovImage {
        let pixels = beauty_sums.len();
        let planes = sums
            .set()
            .iter()
            .map(|aov| {
                let data = match aov {
                    Aov::Object | Aov::Material | Aov::Primitive => {
                        PlaneData::U32((0..pixels).map(|p| sums.id(aov, p)).collect())
                    }
                    Aov::Samples => PlaneData::U32(samples.to_vec()),
                    _ => {
                        let k = AovPlane::suffixes(aov).len();
                        let mut out = vec![0.0f32; pixels * k];
                        for (p, o) in out.chunks_exact_mut(k).enumerate() {
                            sums.resolve(aov, p, samples[p], beauty_sums[p], o);
                        }
                        PlaneData::F32(out)
                    }
                };
                AovPlane { aov, data }
            })
            .collect();
        AovImage { beauty, planes }
    }

    /// The plane of `aov`, if it was asked for.
    pub fn plane(&self, aov: Aov) -> Option<&AovPlane> {
        self.planes.iter().find(|p| p.aov == aov)
    }

    /// The float values of `aov`, if it was asked for and is a float plane.
    pub fn floats(&self, aov: Aov) -> Option<&[f32]> {
        match &self.plane(aov)?.data {
            PlaneData::F32(d) => Some(d),
            PlaneData::U32(_) => None,
        }
    }

    /// What a denoiser takes beside the beauty: the filtered albedo and normal, each as
    /// interleaved f32 RGB (XYZ), row-major; `None` unless both were asked for.
    pub fn denoiser_features(&self) -> Option<(&[f32], &[f32])> {
        Some((self.floats(Aov::Albedo)?, self.floats(Aov::Normal)?))
    }
}
