//! A kd-tree (axis-aligned BSP) built with the surface area heuristic.
//!
//! Build (Wald & Havran, "On building fast kd-trees for ray tracing, and on doing that in
//! O(N log N)", 2006): candidate planes at the edges of each primitive's bounds clipped to the
//! node, found by sorting events per axis and node (O(N log^2 N)); SAH cost with a bonus for
//! cutting off empty space; planar primitives on the cheaper side; a primitive goes to every
//! child its clipped bounds overlap. A depth limit of 8 + 1.3 log2 N and a reference budget
//! (split proportionally between children) bound memory and time on any input.
//! Traversal (Havran 2000; pbrt 4.5): front to back with a stack of (node, t_near, t_far) and
//! a per-query mailbox; ranges are padded by `query::slack` so that rounding cannot lose a
//! hit, and the search ends only once the best hit lies before the next node's range.

mod build;
pub(crate) mod query;

use crate::math::{Aabb, Ray};
use query::{padded_range, slack, Mailbox, PlaneWalk};

/// Hard depth limit, whatever N: it sizes the traversal stack.
const MAX_DEPTH: usize = 48;

/// One node, 8 bytes (pbrt's layout). The low two bits of `bits` are the split axis, or 3 for
/// a leaf; the other 30 hold the index of the child above the plane (the one below is the next
/// node) or the leaf's primitive count. `word` holds the split position's bits or the leaf's
/// first slot in [`KdTree`]'s primitive list.
#[derive(Clone, Copy, Debug)]
struct KdNode {
    word: u32,
    bits: u32,
}

const LEAF: u32 = 3;

impl KdNode {
    fn leaf(first: u32, count: u32) -> Self {
        KdNode {
            word: first,
            bits: (count << 2) | LEAF,
        }
    }

    fn interior(axis: usize, split: f32, above: u32) -> Self {
        KdNode {
            word: split.to_bits(),
            bits: (above << 2) | axis as u32,
        }
    }

    #[inline]
    fn is_leaf(self) -> bool {
        self.bits & 3 == LEAF
    }

    /// Split axis of an interior node (3 for a leaf).
    #[inline]
    fn axis(self) -> usize {
        (self.bits & 3) as usize
    }

    /// Above-child index of an interior node, primitive count of a leaf.
    #[inline]
    fn high(self) -> u32 {
        self.bits >> 2
    }
}

/// An SAH kd-tree over primitives known by their bounds.
#[derive(Clone, Debug)]
pub struct KdTree {
    nodes: Vec<KdNode>,
    prims: Vec<u32>,
    bounds: Aabb,
}

impl Default for KdTree {
    fn default() -> Self {
        KdTree::build(&[])
    }
}

impl KdTree {
    /// Builds over the primitives with valid bounds ([`super::valid_bounds`]); others are
    /// left out (they cannot be hit).
    pub fn build(bounds: &[Aabb]) -> Self {
        let (nodes, prims, all) = build::build(bounds);
        KdTree {
            nodes,
            prims,
            bounds: all,
        }
    }

    /// Bounds of all primitives.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Nearest hit: `test(prim, t_max)` returns a hit parameter (below `t_max`) and payload.
    /// Returns the nearest primitive, its t and its payload.
    #[inline]
    pub fn closest<H: Copy>(
        &self,
        ray: &Ray,
        test: impl FnMut(u32, f32) -> Option<(f32, H)>,
    ) -> Option<(u32, f32, H)> {
        super::closest_by(self, ray, test)
    }

    /// True when `test(prim, ray.t_max)` reports a hit for any primitive; stops at the first.
    #[inline]
    pub fn any(&self, ray: &Ray, test: impl FnMut(u32, f32) -> bool) -> bool {
        super::any_by(self, ray, test)
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<KdNode>() + self.prims.capacity() * 4
    }

    /// Front-to-back traversal shared by both queries. `leaf_prim(prim, limit)` tests one
    /// primitive and returns true to stop; `limit` is the far end of the search, which the
    /// closure shrinks as it finds hits.
    #[inline]
    fn walk(
        &self,
        ray: &Ray,
        limit: &mut f32,
        mut leaf_prim: impl FnMut(u32, &mut f32) -> bool,
    ) -> bool {
        if self.prims.is_empty() {
            return false;
        }
        let inv = ray.dir.recip();
        let pad = slack(ray, &self.bounds);
        let Some((tn, tf)) = padded_range(self.bounds.min, self.bounds.max, ray, inv, pad, *limit)
        else {
            return false;
        };
        let mut mailbox = Mailbox::new();
        // Per-axis ray constants in 4-wide arrays, indexed by the node's 2-bit axis without a
        // bounds check. A ray parallel to an axis (or so nearly that 1/d overflows) never
        // crosses its planes.
        let o = ray.origin.extend(0.0).to_array();
        let d = ray.dir.extend(0.0).to_array();
        let inv4 = inv.extend(0.0).to_array();
        let crosses = [0, 1, 2, 3].map(|a| d[a] != 0.0 && inv4[a].is_finite());
        let positive = d.map(|x| x > 0.0);
        let mut w = PlaneWalk::<MAX_DEPTH>::new(tn, tf);
        loop {
            // Entries are padded below by `pad`, so anything they hold hits at or after `tn`.
            if !(w.tn > *limit) {
                let n = self.nodes[w.node as usize];
                if n.is_leaf() {
                    let first = n.word as usize;
                    for &p in &self.prims[first..first + n.high() as usize] {
                        if !mailbox.seen(p) && leaf_prim(p, limit) {
                            return true;
                        }
                    }
                } else {
                    let axis = n.axis();
                    let split = f32::from_bits(n.word);
                    let (below, above) = (w.node + 1, n.high());
                    if crosses[axis] {
                        // Below `ts` the line is on the side it comes from.
                        let ts = (split - o[axis]) * inv4[axis];
                        let (first, second) = if positive[axis] {
                            (below, above)
                        } else {
                            (above, below)
                        };
                        w.cross(first, second, ts, pad);
                        continue;
                    }
                    // Parallel to the plane: the side(s) holding the origin.
                    match (o[axis] <= split, o[axis] >= split) {
                        (true, true) => {
                            w.push(above, w.tn, w.tf);
                            w.node = below;
                        }
                        (true, false) => w.node = below,
                        _ => w.node = above,
                    }
                    continue;
                }
            }
            if !w.pop() {
                return false;
            }
        }
    }
}

#[cfg(test)]
mod tests;

impl super::LeafWalk for KdTree {
    #[inline(always)]
    fn walk_leaves(
        &self,
        ray: &Ray,
        limit: &mut f32,
        leaf_prim: impl FnMut(u32, &mut f32) -> bool,
    ) -> bool {
        self.walk(ray, limit, leaf_prim)
    }
}
