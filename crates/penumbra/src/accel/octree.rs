//! An adaptive octree.
//!
//! A node holding more than `LEAF_MAX` (8) primitives is cut at its centre into up to eight
//! children (Glassner, "Space subdivision for fast ray tracing", 1984); a primitive is
//! referenced from every child its bounds (clipped to the node) overlap. Axes less than half
//! the node's longest extent are not cut, so flat and elongated scenes get quadtree or binary
//! cuts instead of zero-thickness children that would duplicate every primitive. A split is
//! kept only when its surface-area cost beats a leaf's, and a reference budget shared out in
//! proportion to the children's counts bounds memory; depth is at most `MAX_DEPTH` (12). Each
//! node stores the bounds of what it holds (clipped to its cell), which culls more than the
//! cell would. Nodes live in one array, siblings adjacent. Traversal is front to back: the
//! children the ray enters are pushed on an explicit stack in order of entry t, and a node is
//! skipped once its entry lies past the best hit (padded by `kdtree::query::slack`).

use super::kdtree::query::{padded_range, slack, Mailbox};
use crate::math::{Aabb, Ray, Vec3};

/// Nodes with at most this many primitives are leaves.
const LEAF_MAX: usize = 8;
/// Maximum depth of a leaf (the root is at depth 0).
const MAX_DEPTH: usize = 12;
/// Cost of visiting a node relative to one primitive test, for the split decision.
const TRAVERSAL_COST: f64 = 1.0;
/// References per primitive the whole tree may hold.
const REF_BUDGET: usize = 16;
/// Each level leaves at most 7 siblings pending, plus the 8 children just pushed.
const STACK: usize = 8 * (MAX_DEPTH + 1);
/// Marks an interior node in [`OctNode::meta`].
const INTERIOR: u32 = 1 << 31;

/// One node, 32 bytes: the bounds of its contents, and either `meta = INTERIOR | k` with `k`
/// children at `first..first + k`, or `meta = count` primitives at `first` in the list.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct OctNode {
    min: Vec3,
    first: u32,
    max: Vec3,
    meta: u32,
}

const _: () = assert!(std::mem::size_of::<OctNode>() == 32);

impl OctNode {
    fn new(b: &Aabb, first: usize, meta: u32) -> Self {
        OctNode {
            min: b.min,
            first: first as u32,
            max: b.max,
            meta,
        }
    }
}

/// A primitive's bounds clipped to the cell it is referenced from.
#[derive(Clone, Copy)]
struct Ref {
    prim: u32,
    b: Aabb,
}

/// An adaptive octree over primitives known by their bounds.
#[derive(Clone, Debug)]
pub struct Octree {
    nodes: Vec<OctNode>,
    prims: Vec<u32>,
}

impl Default for Octree {
    fn default() -> Self {
        Octree::build(&[])
    }
}

struct Builder {
    nodes: Vec<OctNode>,
    prims: Vec<u32>,
}

fn area(b: &Aabb) -> f64 {
    let d = [0, 1, 2].map(|a| b.max[a] as f64 - b.min[a] as f64);
    2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0])
}

fn content(refs: &[Ref]) -> Aabb {
    refs.iter().fold(Aabb::EMPTY, |a, r| a.union(&r.b))
}

impl Builder {
    /// Builds the subtree for `refs` (clipped to `cell`) into `nodes[idx]`.
    fn node(&mut self, idx: usize, refs: Vec<Ref>, cell: Aabb, depth: usize, budget: usize) {
        let held = content(&refs);
        let kids = if refs.len() > LEAF_MAX && depth < MAX_DEPTH && self.nodes.len() < 1 << 30 {
            subdivide(&refs, &cell, &held, budget)
        } else {
            None
        };
        let Some(kids) = kids else {
            self.nodes[idx] = OctNode::new(&held, self.prims.len(), refs.len() as u32);
            self.prims.extend(refs.iter().map(|r| r.prim));
            return;
        };
        drop(refs);
        let first = self.nodes.len();
        self.nodes[idx] = OctNode::new(&held, first, INTERIOR | kids.len() as u32);
        self.nodes
            .extend(kids.iter().map(|_| OctNode::new(&Aabb::EMPTY, 0, 0)));
        // Proportional shares: each is at least its child's count, as budget >= the sum.
        let total = kids.iter().map(|k| k.1.len()).sum::<usize>() as u128;
        for (i, (kcell, krefs)) in kids.into_iter().enumerate() {
            let share = (budget as u128 * krefs.len() as u128 / total) as usize;
            self.node(first + i, krefs, kcell, depth + 1, share);
        }
    }
}

/// Cuts `cell` at its centre along its long axes and distributes the references; `None`
/// when that costs more than a leaf (by surface area) or needs more than `budget` references.
/// Returns the non-empty children with their cells.
fn subdivide(
    refs: &[Ref],
    cell: &Aabb,
    held: &Aabb,
    budget: usize,
) -> Option<Vec<(Aabb, Vec<Ref>)>> {
    let held_area = area(held);
    // Contents with no area (all on one segment or point) cannot be separated usefully.
    if !(held_area > 0.0 && held_area.is_finite()) {
        return None;
    }
    let ext = [0, 1, 2].map(|a| cell.max[a] as f64 - cell.min[a] as f64);
    let longest = ext[0].max(ext[1]).max(ext[2]);
    let mut axes = [0usize; 3];
    let mut mid = [0.0f32; 3];
    let mut k = 0;
    for (a, &e) in ext.iter().enumerate() {
        // Halving each term first cannot overflow; a cell too small to hold a float strictly
        // inside is not cut along that axis.
        let c = cell.min[a] * 0.5 + cell.max[a] * 0.5;
        if e > 0.0 && e >= 0.5 * longest && cell.min[a] < c && c < cell.max[a] {
            axes[k] = a;
            mid[k] = c;
            k += 1;
        }
    }
    if k == 0 {
        return None;
    }
    let mut kids: Vec<(Aabb, Vec<Ref>)> = (0..1usize << k)
        .map(|bits| {
            let mut b = *cell;
            for j in 0..k {
                if bits >> j & 1 == 0 {
                    b.max[axes[j]] = mid[j];
                } else {
                    b.min[axes[j]] = mid[j];
                }
            }
            (b, Vec::new())
        })
        .collect();
    for r in refs {
        // Sides of each cut the box touches: bit 0 below, bit 1 above. A box ending on the
        // plane is only on its own side; one lying in the plane is on both.
        let mut sides = [0u8; 3];
        for j in 0..k {
            let (lo, hi, c) = (r.b.min[axes[j]], r.b.max[axes[j]], mid[j]);
            let planar = lo == c && hi == c;
            sides[j] = (lo < c || planar) as u8 | ((hi > c || planar) as u8) << 1;
        }
        for (bits, (kcell, krefs)) in kids.iter_mut().enumerate() {
            if (0..k).all(|j| sides[j] >> (bits >> j & 1) & 1 == 1) {
                let b = Aabb {
                    min: r.b.min.max(kcell.min),
                    max: r.b.max.min(kcell.max),
                };
                krefs.push(Ref { prim: r.prim, b });
            }
        }
    }
    kids.retain(|k| !k.1.is_empty());
    let total: usize = kids.iter().map(|k| k.1.len()).sum();
    let cost = TRAVERSAL_COST
        + kids
            .iter()
            .map(|(_, kr)| area(&content(kr)) / held_area * kr.len() as f64)
            .sum::<f64>();
    (total <= budget && cost < refs.len() as f64).then_some(kids)
}

impl Octree {
    /// Builds over the primitives with valid bounds ([`super::valid_bounds`]); others are
    /// left out (they cannot be hit).
    pub fn build(bounds: &[Aabb]) -> Self {
        let refs: Vec<Ref> = (0..bounds.len() as u32)
            .filter(|&i| super::valid_bounds(&bounds[i as usize]))
            .map(|i| Ref {
                prim: i,
                b: bounds[i as usize],
            })
            .collect();
        let n = refs.len();
        let mut b = Builder {
            nodes: vec![OctNode::new(&Aabb::EMPTY, 0, 0)],
            prims: Vec::with_capacity(2 * n),
        };
        let budget = n.saturating_mul(REF_BUDGET).min(u32::MAX as usize);
        let all = content(&refs);
        b.node(0, refs, all, 0, budget);
        b.nodes.shrink_to_fit();
        b.prims.shrink_to_fit();
        Octree {
            nodes: b.nodes,
            prims: b.prims,
        }
    }

    /// Bounds of all primitives.
    pub fn bounds(&self) -> Aabb {
        Aabb {
            min: self.nodes[0].min,
            max: self.nodes[0].max,
        }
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
        self.nodes.capacity() * std::mem::size_of::<OctNode>() + self.prims.capacity() * 4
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
        let pad = slack(ray, &self.bounds());
        let root = &self.nodes[0];
        let Some((t0, _)) = padded_range(root.min, root.max, ray, inv, pad, *limit) else {
            return false;
        };
        let mut mailbox = Mailbox::new();
        let mut stack = [(0u32, 0.0f32); STACK];
        stack[0] = (0, t0);
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (ni, tn) = stack[sp];
            // Entries are padded below by `pad`: nothing inside hits before `tn`.
            if tn > *limit {
                continue;
            }
            let n = self.nodes[ni as usize];
            let count = n.meta & !INTERIOR;
            if n.meta & INTERIOR == 0 {
                let first = n.first as usize;
                for &p in &self.prims[first..first + count as usize] {
                    if !mailbox.seen(p) && leaf_prim(p, limit) {
                        return true;
                    }
                }
                continue;
            }
            // The children the ray enters, by decreasing entry, then pushed so the nearest
            // ends on top.
            let mut hits = [(0.0f32, 0u32); 8];
            let mut k = 0;
            for c in n.first..n.first + count {
                let ch = &self.nodes[c as usize];
                if let Some((lo, _)) = padded_range(ch.min, ch.max, ray, inv, pad, *limit) {
                    let mut j = k;
                    while j > 0 && hits[j - 1].0 < lo {
                        hits[j] = hits[j - 1];
                        j -= 1;
                    }
                    hits[j] = (lo, c);
                    k += 1;
                }
            }
            for &(lo, c) in &hits[..k] {
                stack[sp] = (c, lo);
                sp += 1;
            }
        }
        false
    }
}

impl super::LeafWalk for Octree {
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

#[cfg(test)]
mod tests {
    use super::super::conformance;
    use super::*;

    conformance::suite!(Octree, pathological_bytes = 4 * REF_BUDGET + 64);

    /// Walks the tree checking its invariants; returns the maximum leaf depth.
    fn check(t: &Octree, node: usize, depth: usize, seen: &mut [u32]) -> usize {
        let n = t.nodes[node];
        let nb = Aabb {
            min: n.min,
            max: n.max,
        };
        if n.meta & INTERIOR == 0 {
            for &p in &t.prims[n.first as usize..(n.first + n.meta) as usize] {
                seen[p as usize] += 1;
            }
            return depth;
        }
        let k = (n.meta & !INTERIOR) as usize;
        assert!((1..=8).contains(&k));
        (n.first as usize..n.first as usize + k)
            .map(|c| {
                let cb = Aabb {
                    min: t.nodes[c].min,
                    max: t.nodes[c].max,
                };
                assert_eq!(nb.union(&cb), nb, "children lie inside their parent");
                check(t, c, depth + 1, seen)
            })
            .max()
            .unwrap()
    }

    #[test]
    fn every_primitive_is_referenced_and_depth_is_bounded() {
        let mut rng = crate::sampling::Pcg32::new(9, 9);
        let tris = conformance::soup(&mut rng, 3000, 0.02, 1.0);
        let bounds: Vec<Aabb> = tris.iter().map(|t| t.bounds()).collect();
        let t = Octree::build(&bounds);
        let mut seen = vec![0; bounds.len()];
        let depth = check(&t, 0, 0, &mut seen);
        assert!(seen.iter().all(|&s| s >= 1));
        assert!((3..=MAX_DEPTH).contains(&depth), "{depth}");
        // Leaves hold few primitives unless a split would not pay.
        let leaves: Vec<u32> = t
            .nodes
            .iter()
            .filter(|n| n.meta & INTERIOR == 0)
            .map(|n| n.meta)
            .collect();
        let avg = leaves.iter().sum::<u32>() as f64 / leaves.len() as f64;
        assert!(avg <= LEAF_MAX as f64, "{avg}");
    }

    #[test]
    fn flat_scenes_are_cut_only_in_their_plane() {
        let mut rng = crate::sampling::Pcg32::new(4, 4);
        let bounds: Vec<Aabb> = (0..2000)
            .map(|_| {
                let p = Vec3::new(rng.next_f32(), rng.next_f32(), 0.5);
                Aabb::from_points(p, p + Vec3::new(0.01, 0.01, 0.0))
            })
            .collect();
        let t = Octree::build(&bounds);
        let interior = t.nodes.iter().filter(|n| n.meta & INTERIOR != 0);
        assert!(interior.clone().count() > 10);
        assert!(interior.clone().all(|n| (n.meta & !INTERIOR) <= 4));
        assert!(
            t.prims.len() < 2 * bounds.len(),
            "{} references",
            t.prims.len()
        );
    }
}
