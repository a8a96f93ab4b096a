//! Random numbers and sample warping.

mod pcg;

pub use pcg::Pcg32;
