//! Checkpoints: the accumulator of a render in progress (per-pixel f64 sums and the number of
//! samples taken), saved atomically so that a render killed at any moment resumes from its
//! last checkpoint and ends with the same image bit for bit as one never interrupted.
//!
//! A file is a header naming the render it belongs to (scene hash, image size, samples per
//! pixel, seed, the AOVs it makes, its adaptive settings), the sums in row-major order, the
//! AOVs' sums, adaptive sampling's per-pixel state, and a checksum of everything before it.
//! All numbers are little-endian:
//!
//! ```text
//! magic "PNBRCKPT" | version u32 | width u32 | height u32 | spp u32 | seed u64
//! | scene hash u64 | samples done u32 | AOV set u32 | noise target f64 | min spp u32
//! | sums: width * height * 3 f64
//! | AOV sums: width * height * k f64 | AOV ids: width * height * 3 u32 (with id AOVs)
//! | squared pass sums: width * height * 3 f64 | samples: width * height u32
//! | active: width * height u8 (these three with adaptive sampling)
//! | FNV-1a 64 of the above
//! ```
//!
//! `k` is [`AovSums::values_per_pixel`] of the set (0 without AOVs); a min spp of 0 means no
//! adaptive sampling (the noise target is then 0). Version 2 added the AOV set and sums,
//! version 3 adaptive sampling's settings and state, version 4 replaced that state's
//! half-buffer by the sums of squared pass sums; older files are refused with that reason.

use super::accum::{passes, Accumulator};
use super::adaptive::{Adaptive, AdaptiveState};
pub use super::scene_hash::{scene_hash, Fnv64};
use crate::aov::{AovSet, AovSums};
use crate::error::{Error, Result};
use crate::film::OutputFile;
use crate::scene::Scene;
use std::path::Path;

/// The first bytes of a CPU render's checkpoint.
pub const MAGIC: &[u8; 8] = b"PNBRCKPT";
/// The first bytes of a GPU render's checkpoint (`penumbra_gpu::checkpoint`), another format:
/// its sums are the GPU's f32 ones, of the GPU's sample streams.
pub const GPU_MAGIC: &[u8; 8] = b"PNBRGPCK";
const VERSION: u32 = 4;
/// Bytes before the sums.
const HEADER_BYTES: usize = 8 + 4 + 4 + 4 + 4 + 8 + 8 + 4 + 4 + 8 + 4;
/// Bytes per pixel of adaptive sampling's state: squared pass sums, samples, active.
const ADAPTIVE_BYTES: u128 = 24 + 4 + 1;

/// What identifies a render: a checkpoint resumes only the render it was written by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderId {
    /// Hash of the built scene ([`scene_hash`]).
    pub scene_hash: u64,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel of the whole render.
    pub spp: u32,
    /// Seed of the sample pattern.
    pub seed: u64,
}

impl RenderId {
    /// The identity of rendering `scene` with `spp` samples per pixel and `seed`.
    pub fn new(scene: &Scene, spp: u32, seed: u64) -> Self {
        RenderId {
            scene_hash: scene_hash(scene),
            width: scene.settings.width,
            height: scene.settings.height,
            spp,
            seed,
        }
    }

    /// Refuses to resume render `want` from the checkpoint `path` of this render where they
    /// differ, saying how.
    pub fn check_resumes(&self, path: &str, want: &RenderId) -> Result<()> {
        let got = self;
        let mut diffs = Vec::new();
        if (got.width, got.height) != (want.width, want.height) {
            diffs.push(format!(
                "image size {}x{} (this render: {}x{})",
                got.width, got.height, want.width, want.height
            ));
        }
        if got.spp != want.spp {
            diffs.push(format!("spp {} (this render: {})", got.spp, want.spp));
        }
        if got.seed != want.seed {
            diffs.push(format!("seed {} (this render: {})", got.seed, want.seed));
        }
        if got.scene_hash != want.scene_hash {
            diffs.push(format!(
                "scene hash {:016x} (this scene: {:016x}; the scene or its settings changed)",
                got.scene_hash, want.scene_hash
            ));
        }
        if diffs.is_empty() {
            Ok(())
        } else {
            Err(Error::Unsupported(format!(
                "{path}: cannot resume: the checkpoint belongs to another render: {}",
                diffs.join(", ")
            )))
        }
    }
}

/// Refuses to resume a render making the AOVs `want` from the checkpoint `path` of one
/// making `got`.
pub fn check_aovs(path: &str, got: AovSet, want: AovSet) -> Result<()> {
    if got == want {
        return Ok(());
    }
    Err(Error::Unsupported(format!(
        "{path}: cannot resume: the checkpoint has the AOVs {} (this render: {})",
        got.names(),
        want.names()
    )))
}

/// Refuses to resume a render sampling adaptively as `want` says from the checkpoint `path`
/// of one sampling as `got` says.
pub fn check_adaptive(path: &str, got: Option<Adaptive>, want: Option<Adaptive>) -> Result<()> {
    if got == want {
        return Ok(());
    }
    let show = |a: Option<Adaptive>| match a {
        Some(a) => format!(
            "noise target {} with at least {} spp",
            a.noise_target, a.min_spp
        ),
        None => "no adaptive sampling".to_string(),
    };
    Err(Error::Unsupported(format!(
        "{path}: cannot resume: the checkpoint has {} (this render: {})",
        show(got),
        show(want)
    )))
}

/// A saved accumulator and the render it belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The render.
    pub id: RenderId,
    /// Sums and samples so far (whole canonical passes).
    pub acc: Accumulator,
}

/// The little-endian u32 at byte `o` of `b`.
fn u32_at_in(b: &[u8], o: usize) -> u32 {
    u32::from_le_bytes(b[o..o + 4].try_into().expect("4 bytes"))
}

/// The name of the file at `path`, for errors, and its bytes.
pub fn read_bytes(path: &Path) -> Result<(String, Vec<u8>)> {
    let name = path.display().to_string();
    match std::fs::read(path) {
        Ok(bytes) => Ok((name, bytes)),
        Err(source) => Err(Error::Read { path: name, source }),
    }
}

/// The error for a file `path` that is not a checkpoint this penumbra can read, saying why.
pub fn invalid(path: &str, message: impl Into<String>) -> Error {
    Error::Read {
        path: path.to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, message.into()),
    }
}

impl Checkpoint {
    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(HEADER_BYTES + self.acc.sums.len() * 24 + 8);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&self.id.width.to_le_bytes());
        out.extend_from_slice(&self.id.height.to_le_bytes());
        out.extend_from_slice(&self.id.spp.to_le_bytes());
        out.extend_from_slice(&self.id.seed.to_le_bytes());
        out.extend_from_slice(&self.id.scene_hash.to_le_bytes());
        out.extend_from_slice(&self.acc.samples.to_le_bytes());
        out.extend_from_slice(&(self.acc.aovs().bits() as u32).to_le_bytes());
        let settings = self.acc.adaptive_settings();
        let target = settings.map_or(0.0, |a| a.noise_target);
        out.extend_from_slice(&target.to_le_bytes());
        out.extend_from_slice(&settings.map_or(0, |a| a.min_spp).to_le_bytes());
        for s in &self.acc.sums {
            for c in s {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        if let Some(aov) = &self.acc.aov {
            for v in aov.values() {
                out.extend_from_slice(&v.to_le_bytes());
            }
            for id in aov.ids().iter().flatten() {
                out.extend_from_slice(&id.to_le_bytes());
            }
        }
        if let Some(a) = &self.acc.adaptive {
            for c in a.squares.iter().flatten() {
                out.extend_from_slice(&c.to_le_bytes());
            }
            for n in &a.counts {
                out.extend_from_slice(&n.to_le_bytes());
            }
            out.extend(a.active.iter().map(|&b| b as u8));
        }
        let mut h = Fnv64::default();
        h.bytes(&out);
        out.extend_from_slice(&h.finish().to_le_bytes());
        out
    }

    /// Reads a checkpoint from its bytes; `path` names it in errors (truncated, corrupted,
    /// not a checkpoint, another version).
    pub fn from_bytes(path: &str, bytes: &[u8]) -> Result<Checkpoint> {
        if bytes.starts_with(GPU_MAGIC) {
            return Err(invalid(
                path,
                "a GPU render's checkpoint: resume it with --device gpu",
            ));
        }
        if bytes.len() < HEADER_BYTES + 8 || &bytes[..8] != MAGIC {
            return Err(invalid(path, "not a penumbra checkpoint"));
        }
        let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
        let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().expect("8 bytes"));
        let version = u32_at(8);
        if version != VERSION {
            let why = match version {
                1 => " (version 2 added the AOVs' sums; render again from the start)",
                2 => {
                    " (version 3 added adaptive sampling's half-buffer and per-pixel samples; \
                     render again from the start)"
                }
                3 => {
                    " (version 4 replaced adaptive sampling's half-buffer by the sums of \
                     squared pass sums; render again from the start)"
                }
                _ => "",
            };
            return Err(invalid(
                path,
                format!("checkpoint format version {version}, this penumbra reads {VERSION}{why}"),
            ));
        }
        let (width, height, spp, seed, scene_hash, samples) = (
            u32_at(12),
            u32_at(16),
            u32_at(20),
            u64_at(24),
            u64_at(32),
            u32_at(40),
        );
        let aovs = u16::try_from(u32_at(44))
            .ok()
            .and_then(AovSet::from_bits)
            .ok_or_else(|| invalid(path, "damaged checkpoint: unknown AOVs"))?;
        let noise_target = f64::from_bits(u64_at(48));
        let min_spp = u32_at(56);
        let settings = match min_spp {
            0 => None,
            _ => Some(
                Adaptive::new(noise_target, Some(min_spp), spp)
                    .map_err(|e| invalid(path, format!("damaged checkpoint: {e}")))?,
            ),
        };
        let pixels = width as usize * height as usize;
        let aov_values = AovSums::values_per_pixel(aovs) as u128;
        let aov_ids = if aovs.has_ids() { 12 } else { 0 };
        let adaptive_bytes = if settings.is_some() {
            ADAPTIVE_BYTES
        } else {
            0
        };
        let per_pixel = 24 + 8 * aov_values + aov_ids + adaptive_bytes;
        let want = (pixels as u128) * per_pixel + HEADER_BYTES as u128 + 8;
        if bytes.len() as u128 != want {
            return Err(invalid(
                path,
                format!(
                    "truncated or damaged checkpoint: {} bytes, a {width}x{height} one has {want}",
                    bytes.len()
                ),
            ));
        }
        let body = &bytes[..bytes.len() - 8];
        let mut h = Fnv64::default();
        h.bytes(body);
        if h.finish() != u64_at(body.len()) {
            return Err(invalid(path, "damaged checkpoint (checksum mismatch)"));
        }
        let on_boundary = samples == 0 || passes(spp).iter().any(|p| p.end == samples);
        if !on_boundary {
            return Err(invalid(path, format!("damaged checkpoint: {samples} samples is not a whole number of passes of {spp}")));
        }
        let f64s = |b: &[u8]| -> Vec<f64> {
            b.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect()
        };
        let (beauty, rest) = body[HEADER_BYTES..].split_at(pixels * 24);
        let sums = f64s(beauty)
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let aov_bytes = pixels * (8 * aov_values as usize + aov_ids as usize);
        let (rest, state) = rest.split_at(aov_bytes);
        let aov = (!aovs.is_empty()).then(|| {
            let (values, ids) = rest.split_at(pixels * 8 * aov_values as usize);
            let ids = ids
                .chunks_exact(12)
                .map(|c| std::array::from_fn(|k| u32_at_in(c, 4 * k)))
                .collect();
            AovSums::from_parts(aovs, pixels, f64s(values), ids, true).expect("sizes checked above")
        });
        let adaptive = settings.map(|settings| {
            let (squares, rest) = state.split_at(pixels * 24);
            let (counts, active) = rest.split_at(pixels * 4);
            AdaptiveState {
                settings,
                squares: f64s(squares)
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .collect(),
                counts: counts.chunks_exact(4).map(|c| u32_at_in(c, 0)).collect(),
                active: active.iter().map(|&b| b != 0).collect(),
            }
        });
        Ok(Checkpoint {
            id: RenderId {
                scene_hash,
                width,
                height,
                spp,
                seed,
            },
            acc: Accumulator {
                width,
                height,
                sums,
                samples,
                aov,
                adaptive,
            },
        })
    }

    /// Writes the checkpoint atomically (temporary file, flush to disk, rename): a crash at
    /// any moment leaves the previous checkpoint or this one, never a mix.
    pub fn write(&self, path: &Path) -> Result<()> {
        OutputFile::create(path)?.write_bytes(&self.to_bytes())
    }

    /// Reads a checkpoint file.
    pub fn read(path: &Path) -> Result<Checkpoint> {
        let (name, bytes) = read_bytes(path)?;
        Checkpoint::from_bytes(&name, &bytes)
    }

    /// Refuses a checkpoint of another render, saying what differs.
    pub fn check(&self, path: &str, want: &RenderId) -> Result<()> {
        self.id.check_resumes(path, want)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Checkpoint {
        let mut acc = Accumulator::new(3, 2);
        for (i, s) in acc.sums.iter_mut().enumerate() {
            *s = [i as f64 * 0.1, -0.0, f64::MAX / (i + 1) as f64];
        }
        acc.samples = 16;
        Checkpoint {
            id: RenderId {
                scene_hash: 0xfeed,
                width: 3,
                height: 2,
                spp: 40,
                seed: 7,
            },
            acc,
        }
    }

    #[test]
    fn round_trips_bit_for_bit() {
        let c = sample();
        let back = Checkpoint::from_bytes("c", &c.to_bytes()).unwrap();
        assert_eq!(back.id, c.id);
        assert_eq!(back.acc.samples, 16);
        let bits = |a: &Accumulator| {
            a.sums
                .iter()
                .flatten()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&back.acc), bits(&c.acc));
    }

    #[test]
    fn damage_is_detected() {
        let bytes = sample().to_bytes();
        let msg = |b: &[u8]| Checkpoint::from_bytes("c.ckpt", b).unwrap_err().to_string();
        assert!(
            msg(&bytes[..bytes.len() - 1]).contains("truncated"),
            "{}",
            msg(&bytes[..bytes.len() - 1])
        );
        let mut flipped = bytes.clone();
        flipped[HEADER_BYTES + 3] ^= 1;
        assert!(msg(&flipped).contains("checksum"));
        assert!(msg(b"PNG....").contains("not a penumbra checkpoint"));
        assert!(msg(b"PNBRGPCK....").contains("resume it with --device gpu"));
        let mut version = bytes.clone();
        version[8] = 9;
        assert!(msg(&version).contains("version 9"));
        version[8] = 1;
        assert!(
            msg(&version).contains("version 1, this penumbra reads 4 (version 2 added the AOVs"),
            "{}",
            msg(&version)
        );
        version[8] = 2;
        assert!(
            msg(&version).contains("version 2, this penumbra reads 4 (version 3 added adaptive"),
            "{}",
            msg(&version)
        );
        version[8] = 3;
        assert!(
            msg(&version).contains("version 3, this penumbra reads 4 (version 4 replaced"),
            "{}",
            msg(&version)
        );
    }

    #[test]
    fn aov_sums_round_trip_and_their_size_is_checked() {
        use crate::aov::{features::FirstHit, AovSet, Features};
        let mut c = sample();
        let set = AovSet::parse("albedo,depth,object,variance").unwrap();
        let mut aov = AovSums::new(set, 6, true);
        let f = Features {
            albedo: crate::math::Vec3::new(0.1, 0.2, 0.3),
            normal: crate::math::Vec3::ZERO,
            first: Some(FirstHit {
                depth: 2.5,
                position: crate::math::Vec3::ONE,
                ids: [4, 5, 6],
            }),
        };
        aov.add_sample(2, &f, 0.75, true);
        aov.add_square(3, crate::math::Vec3::splat(3.0));
        c.acc.aov = Some(aov);
        let bytes = c.to_bytes();
        let back = Checkpoint::from_bytes("c", &bytes).unwrap();
        assert_eq!(back.acc.aov, c.acc.aov);
        assert_eq!(back.acc.aovs(), set);
        let e = Checkpoint::from_bytes("c", &bytes[..bytes.len() - 8])
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
    }

    #[test]
    fn another_render_is_refused_with_the_reason() {
        let c = sample();
        assert!(c.check("c", &c.id).is_ok());
        let other = RenderId {
            spp: 64,
            seed: 8,
            ..c.id
        };
        let e = c.check("c.ckpt", &other).unwrap_err().to_string();
        assert!(
            e.contains("c.ckpt") && e.contains("spp 40 (this render: 64)") && e.contains("seed 7"),
            "{e}"
        );
        let e = c
            .check(
                "c",
                &RenderId {
                    scene_hash: 1,
                    ..c.id
                },
            )
            .unwrap_err()
            .to_string();
        assert!(e.contains("scene hash"), "{e}");
    }
}
