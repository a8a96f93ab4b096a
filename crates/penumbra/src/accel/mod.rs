//! Acceleration structures over a scene's primitives.

pub mod bvh;

pub use bvh::Bvh;
