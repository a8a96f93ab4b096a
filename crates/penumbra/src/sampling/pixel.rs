//! Where in its pixel a camera sample goes: a pure function of (pixel, sample index, spp,
//! seed), so any split of the work gives the same image.

use super::Pcg32;
use crate::math::lanes::{F32s, Mask, F32S_LANES};
use crate::math::Vec2;

/// Mixes the inputs into a generator seed (SplitMix64 finaliser).
#[inline]
pub fn hash(a: u64, b: u64) -> u64 {
    let mut z = a ^ b.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator of sample `sample` of pixel `pixel`.
#[inline]
pub fn sample_rng(pixel: u64, sample: u32, seed: u64) -> Pcg32 {
    Pcg32::new(hash(seed, pixel), sample as u64)
}

/// The generator an integrator draws from for sample `sample` of pixel `pixel` (a stream
/// separate from the pixel jitter's).
#[inline]
pub fn integrator_rng(pixel: u64, sample: u32, seed: u64) -> Pcg32 {
    Pcg32::new(integrator_seed(hash(seed, pixel)), sample as u64)
}

/// The seed of [`integrator_rng`]'s generators of the pixel whose `hash(seed, pixel)` is
/// `pixel_seed` (their stream is the sample).
#[inline]
pub(super) fn integrator_seed(pixel_seed: u64) -> u64 {
    hash(pixel_seed, 0x1A7E_6A70)
}

/// Offset in [0, 1)^2 within the pixel: the centre for a single sample, otherwise stratified
/// jitter (Cook 1984) on the largest square grid of strata that `spp` fills, and uniform
/// jitter for the samples left over.
#[inline]
pub fn pixel_sample(pixel: u64, sample: u32, spp: u32, seed: u64) -> Vec2 {
    pixel_sample_seeded(hash(seed, pixel), sample, spp)
}

/// [`pixel_sample`] given `pixel_seed`, the hash `hash(seed, pixel)` (which a sampler keeps
/// rather than hashing again for each sample).
#[inline]
pub fn pixel_sample_seeded(pixel_seed: u64, sample: u32, spp: u32) -> Vec2 {
    if spp <= 1 {
        return Vec2::splat(0.5);
    }
    let mut rng = Pcg32::new(pixel_seed, sample as u64);
    let (jx, jy) = (rng.next_f32(), rng.next_f32());
    let side = (spp as f64).sqrt() as u32;
    if sample < side * side {
        let (sx, sy) = (sample % side, sample / side);
        Vec2::new(
            (sx as f32 + jx) / side as f32,
            (sy as f32 + jy) / side as f32,
        )
    } else {
        Vec2::new(jx, jy)
    }
}

/// [`pixel_sample_seeded`] of samples `first`, `first + 1`, ... of one pixel, sixteen
/// at once (lane `k` is sample `first + k`), bit for bit: the strata are counted on from
/// `first`'s rather than divided out per lane (integer division has no vector
/// instruction), the rest is lane arithmetic.
#[inline(always)]
pub fn pixel_samples_seeded(pixel_seed: u64, first: u32, spp: u32) -> [F32s; 2] {
    if spp <= 1 {
        return [F32s::splat(0.5); 2];
    }
    let side = (spp as f64).sqrt() as u32;
    let (mut column, mut row) = (F32s::splat(0.0), F32s::splat(0.0));
    let (mut sx, mut sy) = (first % side, first / side);
    for (x, y) in column.0.iter_mut().zip(&mut row.0) {
        (*x, *y) = (sx as f32, sy as f32);
        sx += 1;
        if sx == side {
            (sx, sy) = (0, sy + 1);
        }
    }
    let mut jitter = [F32s::splat(0.0); 2];
    let mut stratified = Mask::splat(false);
    for k in 0..F32S_LANES {
        let sample = first.wrapping_add(k as u32);
        let mut rng = Pcg32::new(pixel_seed, sample as u64);
        jitter[0].0[k] = rng.next_f32();
        jitter[1].0[k] = rng.next_f32();
        stratified.0[k] = sample < side * side;
    }
    let n = side as f32;
    [(column, 0), (row, 1)].map(|(s, a)| stratified.select((s + jitter[a]) / n, jitter[a]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_sample_is_the_centre_and_strata_are_filled_once() {
        assert_eq!(pixel_sample(3, 0, 1, 9), Vec2::splat(0.5));
        let mut hits = [0u32; 16];
        for s in 0..16 {
            let p = pixel_sample(7, s, 16, 1);
            assert!(p.x >= 0.0 && p.x < 1.0 && p.y >= 0.0 && p.y < 1.0);
            hits[(p.y * 4.0) as usize * 4 + (p.x * 4.0) as usize] += 1;
        }
        assert!(hits.iter().all(|&h| h == 1));
        assert_eq!(
            pixel_sample(7, 5, 16, 1),
            pixel_sample(7, 5, 16, 1),
            "pure function"
        );
        assert_ne!(
            pixel_sample(7, 5, 16, 1),
            pixel_sample(7, 5, 16, 2),
            "seed matters"
        );
    }

    #[test]
    fn sixteen_pixel_samples_at_once_are_those_of_one_at_a_time() {
        for spp in [1, 2, 5, 16, 20, 64, 1000] {
            for first in [0, 3, 15, 16, 17, 48, 990] {
                let got = pixel_samples_seeded(0xFEED, first, spp);
                for k in 0..F32S_LANES {
                    let want = pixel_sample_seeded(0xFEED, first + k as u32, spp);
                    let lane = Vec2::new(got[0].0[k], got[1].0[k]);
                    assert_eq!(lane, want, "spp {spp}, sample {}", first + k as u32);
                }
            }
        }
    }
}
