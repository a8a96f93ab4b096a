//! Checkpoints of GPU renders: the accumulators after a whole number of samples per pixel,
//! saved atomically, so that a render stopped at any moment (Ctrl-C, a time limit, a killed
//! process) goes on from its last checkpoint and ends, on the same adapter and driver, with
//! the image of a render never stopped, bit for bit: the kernels add each sample to the sums
//! they find, in sample order (`session.rs`).
//!
//! The GPU's sums are f32 sums of its own sample streams, not the CPU's f64 sums of its
//! streams, so this is a format of its own beside `penumbra::render::checkpoint`'s (each
//! reader names the other's files). All numbers are little-endian:
//!
//! ```text
//! magic "PNBRGPCK" | version u32 | width u32 | height u32 | spp u32 | seed u64
//! | scene hash u64 | samples done u32 | AOV set u32 | noise target f64 | min spp u32
//! | adapter name: bytes u32, UTF-8 | driver: bytes u32, UTF-8
//! | sums: width * height * 4 words (the kernels' accumulator, f32 bits)
//! | with AOVs: squares width * height * 4 words, features width * height * 16 words
//! | with adaptive sampling: its device state width * height * 8 words (`adaptive.rs`),
//!   samples width * height u32
//! | FNV-1a 64 of the above
//! ```
//!
//! A min spp of 0 means no adaptive sampling (the noise target is then 0).

use crate::adaptive::STATE_WORDS;
use penumbra::aov::AovSet;
use penumbra::error::Result;
use penumbra::film::OutputFile;
use penumbra::render::checkpoint::{
    check_adaptive, check_aovs, invalid, read_bytes, Fnv64, GPU_MAGIC, MAGIC as CPU_MAGIC,
};
use penumbra::render::{Adaptive, RenderId};
use std::path::Path;

const VERSION: u32 = 1;

/// Words a pixel's AOVs take: squares (4) and features (16, `aovs.rs`).
const AOV_WORDS: usize = 4 + crate::aovs::FEATURE_FLOATS;

/// A GPU render's accumulators after whole samples, and the render they belong to.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuCheckpoint {
    /// The render.
    pub id: RenderId,
    /// The AOVs it makes.
    pub aovs: AovSet,
    /// Samples per pixel in the sums.
    pub samples: u32,
    /// The adapter that wrote it (another resumes it to the same image in expectation, not
    /// bit for bit).
    pub adapter: String,
    /// That adapter's driver.
    pub driver: String,
    /// The image's accumulator, four words a pixel.
    pub sums: Vec<u32>,
    /// The AOVs' squares (four words a pixel) and feature sums (16), empty without AOVs.
    pub aov_words: Vec<u32>,
    /// Adaptive sampling's settings and state, if the render samples adaptively.
    pub adaptive: Option<AdaptiveCheckpoint>,
}

/// Adaptive sampling's part of a checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveCheckpoint {
    /// The settings.
    pub settings: Adaptive,
    /// The device's state ([`STATE_WORDS`] a pixel: squared pass sums, the pass in progress
    /// and the active flags).
    pub words: Vec<u32>,
    /// Each pixel's samples.
    pub counts: Vec<u32>,
}

impl AdaptiveCheckpoint {
    /// Whether it holds the state of `pixels` pixels.
    pub fn fits(&self, pixels: usize) -> bool {
        self.words.len() == pixels * STATE_WORDS && self.counts.len() == pixels
    }
}

/// Reads `bytes` front to back, every read checked against the end.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len())?;
        let b = &self.bytes[self.at..end];
        self.at = end;
        Some(b)
    }

    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }

    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    fn text(&mut self) -> Option<String> {
        let n = self.u32()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).ok()
    }

    fn words(&mut self, n: usize) -> Option<Vec<u32>> {
        let b = self.take(n.checked_mul(4)?)?;
        Some(
            b.chunks_exact(4)
                .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
                .collect(),
        )
    }
}

impl GpuCheckpoint {
    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let words = self.sums.len() + self.aov_words.len();
        let mut out = Vec::with_capacity(64 + self.adapter.len() + self.driver.len() + 4 * words);
        out.extend_from_slice(GPU_MAGIC);
        for v in [VERSION, self.id.width, self.id.height, self.id.spp] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&self.id.seed.to_le_bytes());
        out.extend_from_slice(&self.id.scene_hash.to_le_bytes());
        out.extend_from_slice(&self.samples.to_le_bytes());
        out.extend_from_slice(&(self.aovs.bits() as u32).to_le_bytes());
        let settings = self.adaptive.as_ref().map(|a| a.settings);
        out.extend_from_slice(&settings.map_or(0.0, |a| a.noise_target).to_le_bytes());
        out.extend_from_slice(&settings.map_or(0, |a| a.min_spp).to_le_bytes());
        for text in [&self.adapter, &self.driver] {
            out.extend_from_slice(&(text.len() as u32).to_le_bytes());
            out.extend_from_slice(text.as_bytes());
        }
        let (state, counts) = match &self.adaptive {
            Some(a) => (&a.words[..], &a.counts[..]),
            None => (&[][..], &[][..]),
        };
        for w in (self.sums.iter().chain(&self.aov_words))
            .chain(state)
            .chain(counts)
        {
            out.extend_from_slice(&w.to_le_bytes());
        }
        let mut h = Fnv64::default();
        h.bytes(&out);
        out.extend_from_slice(&h.finish().to_le_bytes());
        out
    }

    /// Reads a checkpoint from its bytes; `path` names it in errors (truncated, damaged, not
    /// a checkpoint, a CPU render's, another version).
    pub fn from_bytes(path: &str, bytes: &[u8]) -> Result<GpuCheckpoint> {
        if bytes.starts_with(CPU_MAGIC) {
            return Err(invalid(
                path,
                "a CPU render's checkpoint: resume it with --device cpu",
            ));
        }
        if !bytes.starts_with(GPU_MAGIC) {
            return Err(invalid(path, "not a penumbra checkpoint"));
        }
        let damaged = || invalid(path, "truncated or damaged GPU checkpoint");
        if bytes.len() < 16 {
            return Err(damaged());
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        let mut h = Fnv64::default();
        h.bytes(body);
        let mut c = Cursor { bytes: body, at: 8 };
        let version = c.u32().ok_or_else(damaged)?;
        if version != VERSION {
            return Err(invalid(
                path,
                format!("GPU checkpoint format version {version}, this penumbra reads {VERSION}"),
            ));
        }
        if h.finish().to_le_bytes() != sum {
            return Err(invalid(path, "damaged GPU checkpoint (checksum mismatch)"));
        }
        let header = (|| {
            let (width, height, spp) = (c.u32()?, c.u32()?, c.u32()?);
            let (seed, scene_hash, samples) = (c.u64()?, c.u64()?, c.u32()?);
            let aovs = AovSet::from_bits(u16::try_from(c.u32()?).ok()?)?;
            let (noise_target, min_spp) = (f64::from_bits(c.u64()?), c.u32()?);
            let (adapter, driver) = (c.text()?, c.text()?);
            let id = RenderId {
                scene_hash,
                width,
                height,
                spp,
                seed,
            };
            Some((id, samples, aovs, (noise_target, min_spp), adapter, driver))
        })();
        let (id, samples, aovs, adaptive, adapter, driver) = header.ok_or_else(damaged)?;
        let settings = match adaptive {
            (_, 0) => None,
            (target, min_spp) => Some(
                Adaptive::new(target, Some(min_spp), id.spp)
                    .map_err(|e| invalid(path, format!("damaged GPU checkpoint: {e}")))?,
            ),
        };
        if samples > id.spp {
            return Err(invalid(
                path,
                format!("damaged GPU checkpoint: {samples} samples of {}", id.spp),
            ));
        }
        let pixels = id.width as usize * id.height as usize;
        let aov_words = if aovs.is_empty() { 0 } else { AOV_WORDS };
        let sums = c.words(4 * pixels).ok_or_else(damaged)?;
        let aov_words = c.words(aov_words * pixels).ok_or_else(damaged)?;
        let adaptive = match settings {
            Some(settings) => Some(AdaptiveCheckpoint {
                settings,
                words: c.words(STATE_WORDS * pixels).ok_or_else(damaged)?,
                counts: c.words(pixels).ok_or_else(damaged)?,
            }),
            None => None,
        };
        if c.at != body.len() {
            return Err(damaged());
        }
        Ok(GpuCheckpoint {
            id,
            aovs,
            samples,
            adapter,
            driver,
            sums,
            aov_words,
            adaptive,
        })
    }

    /// Writes the checkpoint atomically (temporary file, flush, rename): a crash at any
    /// moment leaves the previous checkpoint or this one.
    pub fn write(&self, path: &Path) -> Result<()> {
        OutputFile::create(path)?.write_bytes(&self.to_bytes())
    }

    /// Reads a checkpoint file.
    pub fn read(path: &Path) -> Result<GpuCheckpoint> {
        let (name, bytes) = read_bytes(path)?;
        GpuCheckpoint::from_bytes(&name, &bytes)
    }

    /// Refuses a checkpoint of another render (`want`, making the AOVs `aovs`, sampling
    /// adaptively as `adaptive` says), saying what differs.
    pub fn check(
        &self,
        path: &str,
        want: &RenderId,
        aovs: AovSet,
        adaptive: Option<Adaptive>,
    ) -> Result<()> {
        self.id.check_resumes(path, want)?;
        check_aovs(path, self.aovs, aovs)?;
        check_adaptive(path, self.adaptive.as_ref().map(|a| a.settings), adaptive)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(aovs: AovSet) -> GpuCheckpoint {
        let pixels = 6;
        let words = if aovs.is_empty() { 0 } else { AOV_WORDS };
        GpuCheckpoint {
            id: RenderId {
                scene_hash: 0xfeed,
                width: 3,
                height: 2,
                spp: 40,
                seed: 7,
            },
            aovs,
            samples: 12,
            adapter: "llvmpipe (LLVM 19, 256 bits)".into(),
            driver: "Mesa 25".into(),
            sums: (0..4 * pixels as u32)
                .map(|i| (i as f32 * 0.1).to_bits())
                .collect(),
            aov_words: (0..(words * pixels) as u32).map(|i| i ^ 0xdead).collect(),
            adaptive: None,
        }
    }

    #[test]
    fn round_trips_bit_for_bit_with_and_without_aovs() {
        for aovs in [
            AovSet::NONE,
            AovSet::parse("albedo,object,variance").unwrap(),
        ] {
            let mut c = sample(aovs);
            assert_eq!(GpuCheckpoint::from_bytes("c", &c.to_bytes()).unwrap(), c);
            c.adaptive = Some(AdaptiveCheckpoint {
                settings: Adaptive::new(0.03, Some(8), 40).unwrap(),
                words: (0..6 * STATE_WORDS as u32).collect(),
                counts: vec![32, 32, 0, 7, 9, 1],
            });
            assert_eq!(GpuCheckpoint::from_bytes("c", &c.to_bytes()).unwrap(), c);
        }
    }

    #[test]
    fn damage_and_other_formats_are_named() {
        let bytes = sample(AovSet::NONE).to_bytes();
        let msg = |b: &[u8]| {
            GpuCheckpoint::from_bytes("g.ckpt", b)
                .unwrap_err()
                .to_string()
        };
        for cut in [1, 8, bytes.len() - 20] {
            let e = msg(&bytes[..bytes.len() - cut]);
            assert!(e.contains("g.ckpt") && e.contains("damaged"), "{e}");
        }
        let mut flipped = bytes.clone();
        flipped[70] ^= 1;
        assert!(msg(&flipped).contains("checksum"));
        let mut version = bytes.clone();
        version[8] = 9;
        assert!(msg(&version).contains("version 9, this penumbra reads 1"));
        assert!(msg(b"PNBRCKPT........").contains("resume it with --device cpu"));
        assert!(msg(b"GIF89a").contains("not a penumbra checkpoint"));
        // A header that claims more samples than the render has is refused even with a
        // matching checksum.
        let mut c = sample(AovSet::NONE);
        c.samples = 41;
        assert!(msg(&c.to_bytes()).contains("41 samples of 40"));
    }

    #[test]
    fn another_render_is_refused_with_the_reason() {
        let c = sample(AovSet::NONE);
        let none = AovSet::NONE;
        assert!(c.check("g", &c.id, none, None).is_ok());
        let other = RenderId { seed: 8, ..c.id };
        let e = c.check("g", &other, none, None).unwrap_err().to_string();
        assert!(e.contains("seed 7 (this render: 8)"), "{e}");
        let depth = AovSet::parse("depth").unwrap();
        let e = c.check("g", &c.id, depth, None).unwrap_err().to_string();
        assert!(e.contains("the checkpoint has the AOVs"), "{e}");
        let adaptive = Adaptive::new(0.05, None, 40).ok();
        let e = c.check("g", &c.id, none, adaptive).unwrap_err().to_string();
        assert!(e.contains("the checkpoint has no adaptive sampling"), "{e}");
    }
}
