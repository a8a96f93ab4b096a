//! The sample streams of sixteen paths side by side, for the path tracer's lanes: each draw
//! takes the next number of every lane whose mask is set, bit for bit what [`Sampler`]'s
//! `next_f32` and `next_2d` give, as loops over the lanes that compile to vector code where
//! the caller is compiled for AVX-512 (64-bit multiplies, rotates, gathers).

use super::{PixelSeeds, Sampler, SamplerKind};
use crate::math::lanes::{F32s, Mask, F32S_LANES};
use crate::sampling::pcg::{to_unit, Pcg32};
use crate::sampling::pixel::{hash, pixel_samples_seeded};
use crate::sampling::sobol::SobolIndex;

/// Sixteen samplers' positions in their streams.
#[derive(Clone, Debug)]
pub struct SamplerLanes {
    kind: SamplerKind,
    state: [u64; F32S_LANES],
    inc: [u64; F32S_LANES],
    sobol: [SobolIndex; F32S_LANES],
    pixel_seed: [u64; F32S_LANES],
    dim: [u64; F32S_LANES],
}

impl Default for SamplerLanes {
    fn default() -> Self {
        SamplerLanes {
            kind: SamplerKind::Stratified,
            state: [0; F32S_LANES],
            inc: [0; F32S_LANES],
            sobol: [SobolIndex::new(0); F32S_LANES],
            pixel_seed: [0; F32S_LANES],
            dim: [0; F32S_LANES],
        }
    }
}

impl SamplerLanes {
    /// Lane `k` takes up `samplers[paths[k]]`'s stream where it stands, for each lane `k` of
    /// `paths` (all samplers must be of one kind); only what their kind draws from.
    #[inline(always)]
    pub fn load(&mut self, samplers: &[Sampler], paths: &[usize]) {
        for (k, &i) in paths.iter().enumerate() {
            self.load_lane(k, &samplers[i]);
        }
    }

    /// Lane `k` takes up `sampler`'s stream where it stands (the lanes' samplers must be of
    /// one kind). Loading each lane when its path is queued, well before the lanes draw,
    /// lets the draws' whole-register reads find the lanes' stores retired: read right after
    /// sixteen scalar stores, a register load waits for them (no store forwarding).
    #[inline(always)]
    pub fn load_lane(&mut self, k: usize, sampler: &Sampler) {
        self.kind = sampler.kind;
        match self.kind {
            SamplerKind::Stratified => (self.state[k], self.inc[k]) = sampler.rng.parts(),
            SamplerKind::Sobol => {
                self.sobol[k] = sampler.sobol;
                self.pixel_seed[k] = sampler.pixel_seed;
                self.dim[k] = sampler.dim;
            }
        }
    }

    /// Hands each lane's position back to the sampler it was loaded from
    /// ([`SamplerLanes::load`] with the same `paths`).
    #[inline(always)]
    pub fn store(&self, samplers: &mut [Sampler], paths: &[usize]) {
        for (k, &i) in paths.iter().enumerate() {
            match self.kind {
                SamplerKind::Stratified => samplers[i].rng.set_state(self.state[k]),
                SamplerKind::Sobol => samplers[i].dim = self.dim[k],
            }
        }
    }

    /// [`Sampler::pixel`] of each lane in `draw`, the lanes loaded from fresh samplers
    /// of the pixel of `seeds`, lane `k` sample `first + k`.
    #[inline(always)]
    pub fn pixel(&mut self, seeds: PixelSeeds, first: u32, spp: u32, draw: Mask) -> [F32s; 2] {
        match self.kind {
            SamplerKind::Stratified => pixel_samples_seeded(seeds.pixel, first, spp),
            SamplerKind::Sobol if spp <= 1 => {
                for k in 0..F32S_LANES {
                    self.dim[k] += draw.0[k] as u64;
                }
                [F32s::splat(0.5); 2]
            }
            SamplerKind::Sobol => self.next_2d(draw),
        }
    }

    /// The next number in [0, 1) of each lane in `draw` (the others: unspecified, their
    /// streams unmoved).
    #[inline(always)]
    pub fn next_f32(&mut self, draw: Mask) -> F32s {
        let mut out = F32s::splat(0.0);
        match self.kind {
            SamplerKind::Stratified => {
                for k in 0..F32S_LANES {
                    let (state, bits) = Pcg32::step(self.state[k], self.inc[k]);
                    self.state[k] = if draw.0[k] { state } else { self.state[k] };
                    out.0[k] = to_unit(bits);
                }
            }
            SamplerKind::Sobol => {
                for k in 0..F32S_LANES {
                    out.0[k] = self.sobol[k].point_1d(hash(self.pixel_seed[k], self.dim[k]));
                    self.dim[k] += draw.0[k] as u64;
                }
            }
        }
        out
    }

    /// The next point in [0, 1)^2 of each lane in `draw`, as [`Sampler::next_2d`].
    #[inline(always)]
    pub fn next_2d(&mut self, draw: Mask) -> [F32s; 2] {
        let mut out = [F32s::splat(0.0); 2];
        match self.kind {
            SamplerKind::Stratified => {
                for k in 0..F32S_LANES {
                    let (first, x) = Pcg32::step(self.state[k], self.inc[k]);
                    let (second, y) = Pcg32::step(first, self.inc[k]);
                    self.state[k] = if draw.0[k] { second } else { self.state[k] };
                    out[0].0[k] = to_unit(x);
                    out[1].0[k] = to_unit(y);
                }
            }
            SamplerKind::Sobol => {
                for k in 0..F32S_LANES {
                    let [x, y] = self.sobol[k].point_2d(hash(self.pixel_seed[k], self.dim[k]));
                    out[0].0[k] = x;
                    out[1].0[k] = y;
                    self.dim[k] += draw.0[k] as u64;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_draw_what_each_sampler_draws_and_only_where_asked() {
        for kind in SamplerKind::ALL {
            let mut samplers: Vec<Sampler> = (0..F32S_LANES as u64)
                .map(|p| Sampler::new(kind, p * 7 + 1, p as u32 % 3, 11))
                .collect();
            let mut alone = samplers.clone();
            let mut lanes = SamplerLanes::default();
            let paths: Vec<usize> = (0..F32S_LANES).collect();
            lanes.load(&samplers, &paths);
            for round in 0..5 {
                let draw = Mask::from_fn(|k| (k + round) % 3 != 0);
                let u = lanes.next_f32(draw);
                let [x, y] = lanes.next_2d(draw);
                for (k, s) in alone.iter_mut().enumerate() {
                    if draw.0[k] {
                        assert_eq!(u.0[k].to_bits(), s.next_f32().to_bits());
                        let p = s.next_2d();
                        assert_eq!([x.0[k], y.0[k]], [p.x, p.y]);
                    }
                }
            }
            lanes.store(&mut samplers, &paths);
            for (k, s) in samplers.iter_mut().enumerate() {
                assert_eq!(s.next_f32(), alone[k].next_f32(), "{kind:?} lane {k}");
            }
        }
    }
}
