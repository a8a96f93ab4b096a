//! SAH kd-tree construction: per node, sorted bound-edge events swept along each axis
//! (Wald & Havran 2006, section 4), recursing depth first.

use super::{KdNode, MAX_DEPTH};
use crate::math::Aabb;

/// Cost of one traversal step relative to one primitive test. Wald & Havran use 15 : 20;
/// equal costs measured best here (shallower trees: steps are not that cheap).
const K_T: f64 = 1.0;
const K_I: f64 = 1.0;
/// Cost factor of a split that leaves one side empty (cutting off empty space pays).
const EMPTY_BONUS: f64 = 0.9;
/// References per primitive the whole tree may hold. Each split divides its node's budget
/// between the children in proportion to their counts, so no input (say many huge boxes over
/// small ones, which SAH would otherwise copy into every leaf) exceeds it.
const REF_BUDGET: usize = 16;
/// Node indices must fit the 30 bits of [`KdNode`]; stop splitting well before.
const MAX_NODES: usize = 1 << 29;

/// A primitive's bounds clipped to the node it is referenced from.
#[derive(Clone, Copy)]
struct Ref {
    prim: u32,
    b: Aabb,
}

/// A chosen split: axis, position, and which side primitives lying in the plane go to.
#[derive(Clone, Copy)]
struct Split {
    axis: usize,
    pos: f32,
    planar_left: bool,
}

struct Builder {
    nodes: Vec<KdNode>,
    prims: Vec<u32>,
    /// Scratch for one axis's events, reused across nodes.
    events: Vec<u64>,
    max_depth: usize,
}

/// Event kinds, in the order they sort at equal position: ends before planar before starts.
const END: u64 = 0;
const PLANAR: u64 = 1;
const START: u64 = 2;

/// Builds nodes (root first) and the leaves' primitive list; returns them with the bounds.
pub(super) fn build(bounds: &[Aabb]) -> (Vec<KdNode>, Vec<u32>, Aabb) {
    let refs: Vec<Ref> = (0..bounds.len() as u32)
        .filter(|&i| super::super::valid_bounds(&bounds[i as usize]))
        .map(|i| Ref {
            prim: i,
            b: bounds[i as usize],
        })
        .collect();
    let all = refs.iter().fold(Aabb::EMPTY, |a, r| a.union(&r.b));
    if refs.is_empty() {
        return (vec![KdNode::leaf(0, 0)], Vec::new(), all);
    }
    let n = refs.len();
    let depth = 8.0 + 1.3 * (n as f64).log2();
    let mut b = Builder {
        nodes: Vec::with_capacity(2 * n),
        prims: Vec::with_capacity(2 * n),
        events: Vec::with_capacity(2 * n),
        max_depth: (depth.round() as usize).min(MAX_DEPTH),
    };
    let budget = n.saturating_mul(REF_BUDGET).min(u32::MAX as usize);
    b.node(refs, all, 0, budget);
    b.nodes.shrink_to_fit();
    b.prims.shrink_to_fit();
    (b.nodes, b.prims, all)
}

/// Surface area in f64, so that huge (finite) boxes do not overflow.
fn area(b: &Aabb) -> f64 {
    let d = [0, 1, 2].map(|a| b.max[a] as f64 - b.min[a] as f64);
    2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0])
}

/// Maps a float to a u32 with the same order (negative values flipped).
fn order_bits(x: f32) -> u32 {
    // + 0.0 turns -0.0 into 0.0 so both name one plane.
    let bits = (x + 0.0).to_bits();
    if bits & 0x8000_0000 != 0 {
        !bits
    } else {
        bits | 0x8000_0000
    }
}

fn from_order_bits(o: u32) -> f32 {
    f32::from_bits(if o & 0x8000_0000 != 0 {
        o & 0x7fff_ffff
    } else {
        !o
    })
}

impl Builder {
    /// Builds the subtree for `refs` (clipped to `cell`) at the next free node index.
    fn node(&mut self, refs: Vec<Ref>, cell: Aabb, depth: usize, budget: usize) {
        let idx = self.nodes.len();
        self.nodes.push(KdNode::leaf(0, 0));
        let split = if depth < self.max_depth && self.nodes.len() < MAX_NODES {
            self.find_split(&refs, &cell, budget)
        } else {
            None
        };
        let Some(s) = split else {
            self.nodes[idx] = KdNode::leaf(self.prims.len() as u32, refs.len() as u32);
            self.prims.extend(refs.iter().map(|r| r.prim));
            return;
        };
        let (left, right) = classify(refs, s);
        let (mut lcell, mut rcell) = (cell, cell);
        lcell.max[s.axis] = s.pos;
        rcell.min[s.axis] = s.pos;
        // Proportional shares: each is at least its child's count, as budget >= the sum.
        let total = (left.len() + right.len()) as u128;
        let lbudget = (budget as u128 * left.len() as u128 / total) as usize;
        self.node(left, lcell, depth + 1, lbudget);
        let above = self.nodes.len() as u32;
        self.node(right, rcell, depth + 1, budget - lbudget);
        self.nodes[idx] = KdNode::interior(s.axis, s.pos, above);
    }

    /// The cheapest SAH split whose reference count fits `budget`, if cheaper than a leaf.
    fn find_split(&mut self, refs: &[Ref], cell: &Aabb, budget: usize) -> Option<Split> {
        let cell_area = area(cell);
        // A cell with no area (a segment or a point) cannot be split usefully.
        if !(cell_area > 0.0 && cell_area.is_finite()) {
            return None;
        }
        let n = refs.len();
        let mut best_cost = K_I * n as f64;
        let mut best = None;
        for axis in 0..3 {
            let (lo, hi) = (cell.min[axis], cell.max[axis]);
            if !(lo < hi) {
                continue;
            }
            let ev = &mut self.events;
            ev.clear();
            for r in refs {
                let (a, b) = (r.b.min[axis], r.b.max[axis]);
                if a == b {
                    ev.push((order_bits(a) as u64) << 2 | PLANAR);
                } else {
                    ev.push((order_bits(a) as u64) << 2 | START);
                    ev.push((order_bits(b) as u64) << 2 | END);
                }
            }
            ev.sort_unstable();
            // Extents of the cell on the other two axes, for the children's areas.
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let du = cell.max[u] as f64 - cell.min[u] as f64;
            let dv = cell.max[v] as f64 - cell.min[v] as f64;
            let side_area = |len: f64| 2.0 * (du * dv + len * (du + dv));
            let (mut nl, mut nr) = (0usize, n);
            let mut i = 0;
            while i < ev.len() {
                let key = ev[i] >> 2;
                let (mut ends, mut planar, mut starts) = (0usize, 0usize, 0usize);
                while i < ev.len() && ev[i] >> 2 == key {
                    match ev[i] & 3 {
                        END => ends += 1,
                        PLANAR => planar += 1,
                        _ => starts += 1,
                    }
                    i += 1;
                }
                // Primitives ending or lying in the plane are no longer (only) on the right.
                nr -= ends + planar;
                let pos = from_order_bits(key as u32);
                // Planes on the cell's faces cut off nothing.
                if pos > lo && pos < hi {
                    let pl = side_area(pos as f64 - lo as f64) / cell_area;
                    let pr = side_area(hi as f64 - pos as f64) / cell_area;
                    let sides: &[(usize, usize, bool)] = if planar == 0 {
                        &[(nl, nr, true)]
                    } else {
                        &[(nl + planar, nr, true), (nl, nr + planar, false)]
                    };
                    for &(cl, cr, planar_left) in sides {
                        if cl + cr > budget {
                            continue;
                        }
                        let mut cost = K_T + K_I * (pl * cl as f64 + pr * cr as f64);
                        if cl == 0 || cr == 0 {
                            cost *= EMPTY_BONUS;
                        }
                        if cost < best_cost {
                            best_cost = cost;
                            best = Some(Split {
                                axis,
                                pos,
                                planar_left,
                            });
                        }
                    }
                }
                nl += starts + planar;
            }
        }
        best
    }
}

/// Distributes references to the children, clipping those that straddle the plane. Matches
/// the sweep's counting: a box ending at the plane is left only, one starting there right only.
fn classify(refs: Vec<Ref>, s: Split) -> (Vec<Ref>, Vec<Ref>) {
    let (mut left, mut right) = (Vec::new(), Vec::new());
    for r in refs {
        let (a, b) = (r.b.min[s.axis], r.b.max[s.axis]);
        if a == b && a == s.pos {
            if s.planar_left {
                left.push(r);
            } else {
                right.push(r);
            }
        } else if b <= s.pos {
            left.push(r);
        } else if a >= s.pos {
            right.push(r);
        } else {
            let (mut l, mut rr) = (r, r);
            l.b.max[s.axis] = s.pos;
            rr.b.min[s.axis] = s.pos;
            left.push(l);
            right.push(rr);
        }
    }
    (left, right)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_bits_sorts_like_floats_and_round_trips() {
        let xs = [-1e30f32, -2.5, -0.0, 0.0, 1e-40, 3.0, 1e38];
        for w in xs.windows(2) {
            assert!(order_bits(w[0]) <= order_bits(w[1]));
        }
        for x in xs {
            assert_eq!(from_order_bits(order_bits(x)), x + 0.0);
        }
    }
}
