//! Random numbers and sample warping.

mod pcg;
mod pixel;
pub mod warp;

pub use pcg::Pcg32;
pub use pixel::{hash, integrator_rng, pixel_sample, sample_rng};
