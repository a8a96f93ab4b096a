//! Acceleration structures over a set of primitives known only by their bounds.
//!
//! Every structure has the same shape: `build(&[Aabb])`, then `closest(ray, test)` and
//! `any(ray, test)`, where `test(prim, t_max)` intersects one primitive. The closure keeps
//! the structures independent of what they index (triangles, spheres, instances) while the
//! per-primitive test still inlines into the traversal.

pub mod brute;
#[cfg(test)]
mod conformance;
pub mod grid;
pub mod kdtree;
mod kind;
pub mod octree;
pub mod wide;

pub use brute::BruteForce;
pub use grid::UniformGrid;
pub use kdtree::KdTree;
pub use kind::{AccelKind, Accelerator};
pub use octree::Octree;
pub use wide::WideBvh;

use crate::math::Aabb;

/// Bounds that a structure can hold: non-empty and finite. Others are left out (nothing can
/// hit them).
#[inline]
pub fn valid_bounds(b: &Aabb) -> bool {
    !b.is_empty() && b.min.is_finite() && b.max.is_finite()
}
