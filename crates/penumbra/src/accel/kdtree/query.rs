//! Per-query helpers shared by the spatial subdivisions (kd-tree, uniform grid, octree): the
//! mailbox, the slab test, and the slack that keeps rounding from losing hits.

use crate::math::{Aabb, Ray, Vec3};

/// Mailbox slots, a power of two: 256 bytes on the stack, cleared once per query.
const SLOTS: usize = 64;

/// A per-query, direct-mapped mailbox (Amanatides & Woo 1987; Kirk & Arvo 1988): remembers
/// the last primitive tested in slot `prim % SLOTS`, so a primitive referenced by several
/// cells along the ray is tested once. It lives on the query's stack, so queries on many
/// threads share nothing. Two primitives that collide in a slot may be tested twice; the test
/// is pure, so that costs time, never a wrong answer.
pub(crate) struct Mailbox([u32; SLOTS]);

impl Mailbox {
    /// An empty mailbox (`u32::MAX` is never a primitive index: ids come from `0..len as u32`).
    #[inline]
    pub(crate) fn new() -> Self {
        Mailbox([u32::MAX; SLOTS])
    }

    /// True when `prim` was already tested in this query; records it otherwise.
    #[inline]
    pub(crate) fn seen(&mut self, prim: u32) -> bool {
        let slot = &mut self.0[prim as usize % SLOTS];
        if *slot == prim {
            return true;
        }
        *slot = prim;
        false
    }
}

/// Slack relative to the parametric size of the scene seen from the origin. Slab tests round
/// at about 3 ulps of that size and the watertight triangle test at about 10 (Woop et al.
/// 2013, section 4.2); 64 leaves a wide margin and is still far below any sensible cell size.
const SLACK: f32 = 64.0 * f32::EPSILON;

/// Slack, in units of t, added to every cell's parametric range: a cell is entered if the ray
/// comes within `slack` of it, and the search ends only when the best hit lies `slack` before
/// the next cell. So rounding in the slab tests and in the primitive test can neither skip a
/// cell holding a hit nor stop before a hit that rounds a few ulps nearer (the results must
/// equal [`super::super::BruteForce`]'s to the bit). Infinite when it cannot be bounded (zero
/// direction, overflow): then every cell the ray may touch is visited.
#[inline]
pub(crate) fn slack(ray: &Ray, bounds: &Aabb) -> f32 {
    let reach = (bounds.min - ray.origin)
        .abs()
        .max((bounds.max - ray.origin).abs())
        .max_element();
    let s = SLACK * reach / ray.dir.abs().max_element();
    // NaN (0 / 0) compares false: make it infinite too.
    if s >= 0.0 {
        s
    } else {
        f32::INFINITY
    }
}

/// Parametric entry and exit of the line along `ray` through the box `[min, max]`, before
/// clipping to the ray's range; entry > exit when it misses. `inv` is `1 / ray.dir`.
#[inline]
pub(crate) fn slab(min: Vec3, max: Vec3, origin: Vec3, inv: Vec3) -> (f32, f32) {
    let t0 = (min - origin) * inv;
    let t1 = (max - origin) * inv;
    let mut near = f32::NEG_INFINITY;
    let mut far = f32::INFINITY;
    for a in 0..3 {
        // NaN is 0 * inf: a ray parallel to this slab with its origin on a face, so inside it
        // for every t. (glam's min/max would propagate it.)
        if !(t0[a].is_nan() || t1[a].is_nan()) {
            near = near.max(t0[a].min(t1[a]));
            far = far.min(t0[a].max(t1[a]));
        }
    }
    (near, far)
}

/// The padded parametric range of the ray in the box, `[entry - slack, exit + slack]` clipped
/// to `(ray.t_min, limit)` before padding, or `None` when even the padded range is empty.
/// NaN (only from infinite slack) counts as a hit: visiting too much is always safe.
#[inline]
pub(crate) fn padded_range(
    min: Vec3,
    max: Vec3,
    ray: &Ray,
    inv: Vec3,
    pad: f32,
    limit: f32,
) -> Option<(f32, f32)> {
    let (near, far) = slab(min, max, ray.origin, inv);
    let lo = near.max(ray.t_min) - pad;
    let hi = far.min(limit) + pad;
    (!(lo > hi)).then_some((lo, hi))
}

/// Where a front-to-back walk through splitting planes stands: the node to visit next, the
/// ray's interval `[tn, tf]` inside it, and the far children left for later. Shared by the
/// kd-tree (axis planes) and the BSP tree (any plane); `D` bounds the pending entries (each
/// the far child of an interior ancestor, so the tree's depth).
pub(crate) struct PlaneWalk<const D: usize> {
    /// The node to visit.
    pub node: u32,
    /// Entry distance into it.
    pub tn: f32,
    /// Exit distance from it.
    pub tf: f32,
    stack: [(u32, f32, f32); D],
    len: usize,
}

impl<const D: usize> PlaneWalk<D> {
    /// At the root, over `[tn, tf]`.
    #[inline(always)]
    pub(crate) fn new(tn: f32, tf: f32) -> Self {
        PlaneWalk {
            node: 0,
            tn,
            tf,
            stack: [(0, 0.0, 0.0); D],
            len: 0,
        }
    }

    /// The ray crosses the node's plane at `t`, give or take `pad`, going from child `first`
    /// into `second`: visit `first` over the part of the interval before the plane and
    /// `second` over the part after, leaving `second` for later when both are needed.
    #[inline(always)]
    pub(crate) fn cross(&mut self, first: u32, second: u32, t: f32, pad: f32) {
        let visit_first = !(t + pad < self.tn);
        let visit_second = !(t - pad > self.tf);
        if visit_first && visit_second {
            self.push(second, self.tn.max(t - pad), self.tf);
            self.node = first;
            self.tf = self.tf.min(t + pad);
        } else if visit_first {
            self.node = first;
        } else {
            self.node = second;
            self.tn = self.tn.max(t - pad);
        }
    }

    /// Leaves `node` over `[tn, tf]` for later.
    #[inline(always)]
    pub(crate) fn push(&mut self, node: u32, tn: f32, tf: f32) {
        self.stack[self.len] = (node, tn, tf);
        self.len += 1;
    }

    /// Takes the latest entry left for later; false when there is none.
    #[inline(always)]
    pub(crate) fn pop(&mut self) -> bool {
        if self.len == 0 {
            return false;
        }
        self.len -= 1;
        (self.node, self.tn, self.tf) = self.stack[self.len];
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mailbox_remembers_until_a_collision_evicts() {
        let mut m = Mailbox::new();
        assert!(!m.seen(3));
        assert!(m.seen(3));
        assert!(!m.seen(3 + SLOTS as u32));
        assert!(!m.seen(3), "evicted by the colliding id");
        assert!(!m.seen(4));
    }

    #[test]
    fn slab_treats_a_parallel_ray_on_a_face_as_inside() {
        let (min, max) = (Vec3::ZERO, Vec3::ONE);
        let o = Vec3::new(0.0, 0.5, -1.0);
        let d = Vec3::new(0.0, 0.0, 1.0);
        let (n, f) = slab(min, max, o, d.recip());
        assert_eq!((n, f), (1.0, 2.0));
        // Off the face: misses.
        let (n, f) = slab(min, max, Vec3::new(-0.1, 0.5, -1.0), d.recip());
        assert!(n > f);
    }

    #[test]
    fn slack_is_infinite_for_a_zero_direction() {
        let b = Aabb::from_points(Vec3::ZERO, Vec3::ONE);
        assert_eq!(slack(&Ray::new(Vec3::ZERO, Vec3::ZERO), &b), f32::INFINITY);
        let s = slack(&Ray::new(Vec3::splat(-1.0), Vec3::X), &b);
        assert!(s > 0.0 && s < 1e-4);
    }
}
