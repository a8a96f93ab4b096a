//! Random numbers, sample patterns, pixel filters and sample warping.

pub mod distribution;
mod filter;
mod pcg;
mod pixel;
mod sampler;
mod sobol;
pub mod warp;

pub use filter::{FilterSampler, PixelFilter};
pub use pcg::Pcg32;
pub use pixel::{
    hash, integrator_rng, pixel_sample, pixel_sample_seeded, pixel_samples_seeded, sample_rng,
};
pub use sampler::{PixelSeeds, Sampler, SamplerKind, SamplerLanes};
