//! The light BVH (pbrt-v4's `BVHLightSampler`, after Conty and Kulla 2018): a binary tree
//! over the emitters whose nodes bound position, power and emission directions
//! ([`LightBounds`]), so that a shading point chooses a light in proportion to an estimate of
//! what each brings to it rather than to power alone. Traversal chooses a child in proportion
//! to its importance at the point, re-scaling one uniform number at each level; the
//! probability of a given light is found by walking from the root along its bit trail.
//!
//! Lights of infinite extent (an environment light, a later issue) are not in the tree: they
//! would be chosen before it, each with probability 1 / (their count + 1) as pbrt-v4 does,
//! the tree taking the rest (the place is [`LightBvh::pick`]).

use super::bounds::{emitter_power, split_cost, LightBounds};
use super::Emitter;
use crate::math::{Aabb, Vec3};

/// A node of the tree: the bounds of its emitters and where its children or its emitter are.
/// Plain data, read at every level of a traversal.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
struct LightNode {
    lo: [f32; 3],
    hi: [f32; 3],
    /// Axis of the cone of normals.
    w: [f32; 3],
    phi: f32,
    cos_o: f32,
    cos_e: f32,
    /// Interior node: the second child (the first is the next node). Leaf: the emitter.
    child_or_emitter: u32,
    /// 1 for a leaf, 0 for an interior node.
    leaf: u32,
}

const _: () = assert!(std::mem::size_of::<LightNode>() == 56);

impl LightNode {
    fn bounds(&self) -> LightBounds {
        LightBounds {
            bounds: Aabb {
                min: Vec3::from(self.lo),
                max: Vec3::from(self.hi),
            },
            phi: self.phi,
            w: Vec3::from(self.w),
            cos_o: self.cos_o,
            cos_e: self.cos_e,
        }
    }

    fn new(b: &LightBounds, leaf: bool, child_or_emitter: u32) -> LightNode {
        LightNode {
            lo: b.bounds.min.into(),
            hi: b.bounds.max.into(),
            w: b.w.into(),
            phi: b.phi,
            cos_o: b.cos_o,
            cos_e: b.cos_e,
            child_or_emitter,
            leaf: leaf as u32,
        }
    }
}

/// The bit trail of an emitter that is not in the tree (no power while others have some):
/// it is never chosen. No real trail is all ones (trails end with zeros above the depth,
/// which stays below 64).
const NOT_IN_TREE: u64 = u64::MAX;

/// Splits below this depth minimise pbrt-v4's cost; deeper ones halve the emitters, so that
/// no trail is longer than `SAH_DEPTH + log2(emitters)` < 64 bits.
const SAH_DEPTH: u32 = 32;

/// Buckets of the split search along each axis (pbrt-v4's).
const BUCKETS: usize = 12;

/// The largest f32 below 1: re-scaled numbers stay in [0, 1).
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// A BVH over a scene's emitters for choosing one per shading point.
#[derive(Clone, Debug, Default)]
pub struct LightBvh {
    /// Depth-first: a node's first child follows it.
    nodes: Vec<LightNode>,
    /// Per emitter, the branches from the root to its leaf (bit k: the second child at
    /// depth k), or [`NOT_IN_TREE`].
    trails: Vec<u64>,
    /// The depth of the deepest leaf.
    depth: u32,
}

impl LightBvh {
    /// The tree over `emitters`. Emitters of no power are left out (never chosen) unless
    /// none has power, when all are weighed alike (the power selection's rule).
    pub fn new(emitters: &[Emitter]) -> LightBvh {
        let power: Vec<f32> = emitters.iter().map(|e| emitter_power(e) as f32).collect();
        let any = power.iter().any(|&p| p > 0.0);
        let mut items: Vec<(u32, LightBounds)> = emitters
            .iter()
            .zip(&power)
            .enumerate()
            .filter(|(_, (_, &p))| !any || p > 0.0)
            .map(|(i, (e, &p))| {
                (
                    i as u32,
                    LightBounds::of_emitter(e, if any { p } else { 1.0 }),
                )
            })
            .collect();
        let mut bvh = LightBvh {
            nodes: Vec::with_capacity(2 * items.len()),
            trails: vec![NOT_IN_TREE; emitters.len()],
            depth: 0,
        };
        if !items.is_empty() {
            bvh.build(&mut items, 0, 0);
        }
        bvh
    }

    /// Appends the subtree over `items` (at `depth`, reached by `trail`), returns its bounds.
    fn build(&mut self, items: &mut [(u32, LightBounds)], trail: u64, depth: u32) -> LightBounds {
        if let [(e, b)] = items {
            self.trails[*e as usize] = trail;
            self.depth = self.depth.max(depth);
            self.nodes.push(LightNode::new(b, true, *e));
            return *b;
        }
        let mid = split(items, depth);
        let at = self.nodes.len();
        self.nodes.push(LightNode::new(&items[0].1, false, 0));
        let (first, second) = items.split_at_mut(mid);
        let b0 = self.build(first, trail, depth + 1);
        self.nodes[at].child_or_emitter = self.nodes.len() as u32;
        let b1 = self.build(second, trail | 1 << depth, depth + 1);
        let b = b0.union(&b1);
        self.nodes[at] = LightNode::new(&b, false, self.nodes[at].child_or_emitter);
        b
    }

    /// No emitter to choose.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Probability that the first child of interior node `at` is chosen for the point `p`
    /// with normal `n`: in proportion to the children's importance, or to their power where
    /// neither has any (every light is then as useless as any other, and every point keeps a
    /// full distribution: the probabilities sum to one everywhere).
    #[inline]
    fn first_child_probability(&self, at: usize, p: Vec3, n: Vec3) -> f32 {
        let (c0, c1) = (
            &self.nodes[at + 1],
            &self.nodes[self.nodes[at].child_or_emitter as usize],
        );
        let (i0, i1) = (c0.bounds().importance(p, n), c1.bounds().importance(p, n));
        let sum = i0 + i1;
        if sum > 0.0 && sum.is_finite() {
            i0 / sum
        } else {
            c0.phi / (c0.phi + c1.phi)
        }
    }

    /// The emitter that `u` in [0, 1) chooses for the point `p` with shading normal `n`, and
    /// the probability of that choice; `None` without emitters. An infinite light would be
    /// chosen here, before the tree, by a share of `u` (see the module's note).
    pub fn pick(&self, u: f32, p: Vec3, n: Vec3) -> Option<(usize, f32)> {
        if self.nodes.is_empty() {
            return None;
        }
        let (mut at, mut u, mut pmf) = (0usize, u, 1.0f32);
        loop {
            let node = &self.nodes[at];
            if node.leaf != 0 {
                return Some((node.child_or_emitter as usize, pmf));
            }
            let p0 = self.first_child_probability(at, p, n);
            if u < p0 {
                u = (u / p0).min(ONE_MINUS_EPSILON);
                pmf *= p0;
                at += 1;
            } else {
                let p1 = 1.0 - p0;
                u = ((u - p0) / p1).min(ONE_MINUS_EPSILON);
                pmf *= p1;
                at = node.child_or_emitter as usize;
            }
        }
    }

    /// Probability that [`LightBvh::pick`] chooses emitter `i` for the point `p` with normal
    /// `n`: the product of the branch probabilities along its trail, the same arithmetic as
    /// the traversal's.
    pub fn probability(&self, i: usize, p: Vec3, n: Vec3) -> f32 {
        let mut trail = self.trails[i];
        if trail == NOT_IN_TREE {
            return 0.0;
        }
        let (mut at, mut pmf) = (0usize, 1.0f32);
        loop {
            let node = &self.nodes[at];
            if node.leaf != 0 {
                debug_assert_eq!(node.child_or_emitter as usize, i);
                return pmf;
            }
            let p0 = self.first_child_probability(at, p, n);
            if trail & 1 == 0 {
                pmf *= p0;
                at += 1;
            } else {
                pmf *= 1.0 - p0;
                at = node.child_or_emitter as usize;
            }
            trail >>= 1;
        }
    }

    /// The depth of the deepest leaf (for tests and reports).
    pub fn depth(&self) -> u32 {
        self.depth
    }
}

/// Orders `items` (two or more) so that the first `mid` go to the first child, returns
/// `mid`: pbrt-v4's bucketed search for the cheapest split ([`split_cost`]) over the three
/// axes of the centroids' box; halves by the widest axis where no split is found or the
/// tree is deep.
fn split(items: &mut [(u32, LightBounds)], depth: u32) -> usize {
    let centroids = items
        .iter()
        .fold(Aabb::EMPTY, |b, (_, l)| b.grow(l.centroid()));
    let bounds = items
        .iter()
        .fold(Aabb::EMPTY, |b, (_, l)| b.union(&l.bounds));
    let bucket = |c: Vec3, dim: usize| {
        let (lo, hi) = (centroids.min[dim], centroids.max[dim]);
        (((c[dim] - lo) / (hi - lo) * BUCKETS as f32) as usize).min(BUCKETS - 1)
    };
    let mut best: Option<(f32, usize, usize)> = None;
    if depth < SAH_DEPTH {
        for dim in 0..3 {
            if centroids.max[dim] == centroids.min[dim] {
                continue;
            }
            let mut buckets: [Option<LightBounds>; BUCKETS] = [None; BUCKETS];
            for (_, l) in items.iter() {
                let b = &mut buckets[bucket(l.centroid(), dim)];
                *b = Some(b.map_or(*l, |x| x.union(l)));
            }
            // The bounds of the buckets below each cut and from it on, one sweep each way
            // (a union merges cones by trigonometry: the build's main cost).
            let merge = |acc: Option<LightBounds>, b: &Option<LightBounds>| match (acc, b) {
                (Some(a), Some(b)) => Some(a.union(b)),
                (a, b) => a.or(*b),
            };
            let mut below = [None; BUCKETS + 1];
            let mut from = [None; BUCKETS + 1];
            for k in 1..=BUCKETS {
                below[k] = merge(below[k - 1], &buckets[k - 1]);
                let j = BUCKETS - k;
                from[j] = merge(from[j + 1], &buckets[j]);
            }
            for cut in 1..BUCKETS {
                let (Some(b0), Some(b1)) = (below[cut], from[cut]) else {
                    continue;
                };
                let cost = split_cost(&b0, &bounds, dim) + split_cost(&b1, &bounds, dim);
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, dim, cut));
                }
            }
        }
    }
    if let Some((_, dim, cut)) = best {
        // A stable partition: the build, and so the images, do not depend on sort details.
        let (mut first, second): (Vec<_>, Vec<_>) = items
            .iter()
            .partition(|(_, l)| bucket(l.centroid(), dim) < cut);
        let mid = first.len();
        if mid > 0 && mid < items.len() {
            first.extend(second);
            items.copy_from_slice(&first);
            return mid;
        }
    }
    let dim = centroids.largest_axis();
    items.sort_by(|a, b| a.1.centroid()[dim].total_cmp(&b.1.centroid()[dim]));
    items.len() / 2
}

#[cfg(test)]
mod tests;
