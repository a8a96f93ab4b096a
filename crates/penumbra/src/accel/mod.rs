//! Acceleration structures over a set of primitives known only by their bounds.
//!
//! Every structure has the same shape: `build(&[Aabb])`, then `closest(ray, test)` and
//! `any(ray, test)`, where `test(prim, t_max)` intersects one primitive. The closure keeps
//! the structures independent of what they index (triangles, spheres, instances) while the
//! per-primitive test still inlines into the traversal.

pub mod brute;
pub mod bsp;
#[cfg(test)]
pub(crate) mod conformance;
pub mod grid;
pub mod kdtree;
mod kind;
pub mod octree;
pub mod wide;

pub use brute::BruteForce;
pub use bsp::{Bsp, BspSplit};
pub use grid::UniformGrid;
pub use kdtree::KdTree;
pub use kind::{AccelKind, Accelerator};
pub use octree::Octree;
pub use wide::WideBvh;

use crate::math::{Aabb, Ray};

/// Bounds that a structure can hold: non-empty and finite. Others are left out (nothing can
/// hit them).
#[inline]
pub fn valid_bounds(b: &Aabb) -> bool {
    !b.is_empty() && b.min.is_finite() && b.max.is_finite()
}

/// A structure that visits candidate primitives along a ray, front to back where it can:
/// `leaf_prim(prim, limit)` tests one and returns true to stop; `limit` is the far end of the
/// search, which `leaf_prim` shrinks as it finds hits. The spatial structures implement only
/// this; [`closest_by`] and [`any_by`] are the two queries on top of it.
pub(crate) trait LeafWalk {
    /// Walks the candidates of `ray` up to `limit`.
    fn walk_leaves(
        &self,
        ray: &Ray,
        limit: &mut f32,
        leaf_prim: impl FnMut(u32, &mut f32) -> bool,
    ) -> bool;
}

/// Nearest hit over a [`LeafWalk`]: `test(prim, t_max)` returns a hit parameter and payload.
#[inline(always)]
pub(crate) fn closest_by<H: Copy>(
    w: &impl LeafWalk,
    ray: &Ray,
    mut test: impl FnMut(u32, f32) -> Option<(f32, H)>,
) -> Option<(u32, f32, H)> {
    let mut best = None;
    let mut t_max = ray.t_max;
    w.walk_leaves(ray, &mut t_max, |prim, t_max| {
        if let Some((t, h)) = test(prim, *t_max) {
            if t < *t_max {
                *t_max = t;
                best = Some((prim, t, h));
            }
        }
        false
    });
    best
}

/// Any hit over a [`LeafWalk`]: true as soon as `test(prim, t_max)` reports one.
#[inline(always)]
pub(crate) fn any_by(w: &impl LeafWalk, ray: &Ray, mut test: impl FnMut(u32, f32) -> bool) -> bool {
    let mut t_max = ray.t_max;
    w.walk_leaves(ray, &mut t_max, |prim, t_max| test(prim, *t_max))
}
