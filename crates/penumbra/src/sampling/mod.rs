//! Random numbers and sample warping.

mod pcg;
mod pixel;

pub use pcg::Pcg32;
pub use pixel::{hash, pixel_sample, sample_rng};
