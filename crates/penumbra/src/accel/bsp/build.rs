//! BSP construction, depth first: per node, choose a plane by the strategy ([`BspSplit`]),
//! file every primitive on the side(s) it reaches, recurse behind then in front.

use super::cell::Cell;
use super::plane::Plane;
use super::{BspNode, BspSplit, MAX_DEPTH};
use crate::math::{Aabb, Vec3};
use crate::sampling::Pcg32;

/// Cost of one traversal step relative to one primitive test (as the kd-tree's).
const K_T: f64 = 1.0;
const K_I: f64 = 1.0;
/// References per primitive the whole tree may hold, divided between children in proportion
/// to their counts (as the kd-tree's budget), so that no input makes the tree explode.
const REF_BUDGET: usize = 16;
/// Node indices are u32; stop splitting well before they run out.
const MAX_NODES: usize = 1 << 30;
/// The random strategy leaves nodes of at most this many primitives unsplit.
const LEAF_SIZE: usize = 4;
/// Draws before the random strategy gives a node up as a leaf (when every plane drawn leaves
/// all primitives on one side, or exceeds the budget).
const ATTEMPTS: usize = 8;
/// Primitives whose planes the best strategy weighs at a node (all of them when fewer).
const SAMPLES: usize = 8;

/// What is known of the primitives: bounds, and vertices when they are triangles.
struct Shapes<'a> {
    bounds: &'a [Aabb],
    triangles: Option<&'a [[Vec3; 3]]>,
}

impl Shapes<'_> {
    /// The sides of `p` that `prim` may reach, (back, front); never neither.
    fn sides(&self, prim: u32, p: &Plane) -> (bool, bool) {
        let (back, front) = match self.triangles {
            Some(t) => p.sides_of_points(&t[prim as usize]),
            None => p.sides_of_box(&self.bounds[prim as usize]),
        };
        // Only NaN (vertices outside their finite bounds: a caller's bug) gives neither;
        // filing such a primitive on both sides keeps it reachable.
        if back || front {
            (back, front)
        } else {
            (true, true)
        }
    }

    /// The candidate plane `prim` offers: a triangle's own, else fallback orientation `k`
    /// through its bounds' centre.
    fn plane(&self, prim: u32, k: usize) -> Option<Plane> {
        self.triangles
            .and_then(|t| Plane::of_triangle(&t[prim as usize]))
            .or_else(|| Plane::through_centre(&self.bounds[prim as usize], k))
    }
}

struct Builder<'a> {
    shapes: Shapes<'a>,
    split: BspSplit,
    rng: Pcg32,
    nodes: Vec<BspNode>,
    prims: Vec<u32>,
    max_depth: usize,
    /// Scratch for centroid coordinates, reused across nodes.
    coords: Vec<f32>,
}

/// Builds nodes (root first) and the leaves' primitive list; returns them with the bounds.
pub(super) fn build(
    bounds: &[Aabb],
    triangles: Option<&[[Vec3; 3]]>,
    split: BspSplit,
    seed: u64,
) -> (Vec<BspNode>, Vec<u32>, Aabb) {
    let refs: Vec<u32> = (0..bounds.len() as u32)
        .filter(|&i| super::super::valid_bounds(&bounds[i as usize]))
        .collect();
    let all = refs
        .iter()
        .fold(Aabb::EMPTY, |a, &i| a.union(&bounds[i as usize]));
    if refs.is_empty() {
        return (vec![BspNode::leaf(0, 0)], Vec::new(), all);
    }
    let n = refs.len();
    let depth = 8.0 + 1.3 * (n as f64).log2();
    let mut b = Builder {
        shapes: Shapes { bounds, triangles },
        split,
        rng: Pcg32::new(seed, 0xb5b),
        nodes: Vec::with_capacity(2 * n),
        prims: Vec::with_capacity(2 * n),
        max_depth: (depth.round() as usize).min(MAX_DEPTH),
        coords: Vec::new(),
    };
    let budget = n.saturating_mul(REF_BUDGET).min(u32::MAX as usize - 1);
    let cell = Cell::from_box(all.min.as_dvec3(), all.max.as_dvec3());
    b.node(refs, cell, 0, budget);
    b.nodes.shrink_to_fit();
    b.prims.shrink_to_fit();
    (b.nodes, b.prims, all)
}

impl Builder<'_> {
    /// Builds the subtree for `refs` in `cell` at the next free node index.
    fn node(&mut self, refs: Vec<u32>, cell: Cell, depth: usize, budget: usize) {
        let idx = self.nodes.len();
        self.nodes.push(BspNode::leaf(0, 0));
        let plane = if depth < self.max_depth && self.nodes.len() < MAX_NODES {
            match self.split {
                BspSplit::RandomPolygon => self.random_plane(&refs, budget),
                BspSplit::Best => self.best_plane(&refs, &cell, budget),
            }
        } else {
            None
        };
        let Some(p) = plane else {
            self.nodes[idx] = BspNode::leaf(self.prims.len() as u32, refs.len() as u32);
            self.prims.extend_from_slice(&refs);
            return;
        };
        let (mut back, mut front) = (Vec::new(), Vec::new());
        for &prim in &refs {
            let (b, f) = self.shapes.sides(prim, &p);
            if b {
                back.push(prim);
            }
            if f {
                front.push(prim);
            }
        }
        drop(refs);
        let (back_cell, front_cell) = cell.split(&p);
        drop(cell);
        // Proportional shares: each is at least its child's count, as budget >= the sum.
        let total = (back.len() + front.len()) as u128;
        let back_budget = (budget as u128 * back.len() as u128 / total) as usize;
        self.node(back, back_cell, depth + 1, back_budget);
        let front_idx = self.nodes.len() as u32;
        self.node(front, front_cell, depth + 1, budget - back_budget);
        self.nodes[idx] = BspNode::interior(p.n, p.d, front_idx);
    }

    /// References behind and in front of `p`.
    fn counts(&self, refs: &[u32], p: &Plane) -> (usize, usize) {
        refs.iter().fold((0, 0), |(nb, nf), &prim| {
            let (b, f) = self.shapes.sides(prim, p);
            (nb + b as usize, nf + f as usize)
        })
    }

    /// A random primitive of `refs`.
    fn draw(&mut self, refs: &[u32]) -> u32 {
        refs[((self.rng.next_u32() as u64 * refs.len() as u64) >> 32) as usize]
    }

    /// The classic choice: the plane of a random primitive, redrawn (a few times) while it
    /// leaves every primitive on one side or exceeds the budget.
    fn random_plane(&mut self, refs: &[u32], budget: usize) -> Option<Plane> {
        let n = refs.len();
        if n <= LEAF_SIZE {
            return None;
        }
        for _ in 0..ATTEMPTS {
            let prim = self.draw(refs);
            let k = self.rng.next_u32() as usize;
            let Some(p) = self.shapes.plane(prim, k) else {
                continue;
            };
            let (nb, nf) = self.counts(refs, &p);
            if nb < n && nf < n && nb + nf <= budget {
                return Some(p);
            }
        }
        None
    }

    /// The candidates' cheapest by the SAH over convex cells, if cheaper than a leaf.
    fn best_plane(&mut self, refs: &[u32], cell: &Cell, budget: usize) -> Option<Plane> {
        let n = refs.len();
        let area = cell.area();
        // A cell with no area (a segment or a point) cannot be split usefully.
        if n == 0 || !(area > 0.0 && area.is_finite()) {
            return None;
        }
        let mut candidates = Vec::with_capacity(SAMPLES + 3);
        if n <= SAMPLES {
            candidates.extend(
                refs.iter()
                    .enumerate()
                    .map(|(k, &p)| self.shapes.plane(p, k)),
            );
        } else {
            for _ in 0..SAMPLES {
                let prim = self.draw(refs);
                let k = self.rng.next_u32() as usize;
                candidates.push(self.shapes.plane(prim, k));
            }
        }
        for axis in 0..3 {
            self.coords.clear();
            let bounds = self.shapes.bounds;
            self.coords.extend(refs.iter().map(|&p| {
                let b = &bounds[p as usize];
                // Halves first: the sum of two finite f32s may overflow.
                b.min[axis] * 0.5 + b.max[axis] * 0.5
            }));
            let (_, median, _) = self.coords.select_nth_unstable_by(n / 2, f32::total_cmp);
            candidates.push(Plane::axis(axis, *median));
        }
        let mut best = None;
        let mut best_cost = K_I * n as f64;
        for p in candidates.into_iter().flatten() {
            let (nb, nf) = self.counts(refs, &p);
            // The parts' areas sum to at least the cell's (the cap counts twice), so the
            // cost is at least K_T + K_I min(nb, nf): no need to clip for a hopeless plane.
            if nb + nf > budget || K_T + K_I * nb.min(nf) as f64 >= best_cost {
                continue;
            }
            let (ab, af) = cell.split_areas(&p);
            let cost = K_T + K_I * (nb as f64 * ab + nf as f64 * af) / area;
            if cost < best_cost {
                best_cost = cost;
                best = Some(p);
            }
        }
        best
    }
}
