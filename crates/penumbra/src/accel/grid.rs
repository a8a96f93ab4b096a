//! A uniform grid traversed by 3D-DDA.
//!
//! Resolution after Cleary & Wyvill ("Analysis of an algorithm for fast ray tracing using
//! uniform space subdivision", 1988) and pbrt v1: cubic cells, λ N^(1/3) along each axis of a
//! cubic scene (λ = 3). Where pbrt fixes the count along the longest axis, the cell size here
//! gives λ^k N cells over the k axes at least a cell thick, so flat and thin scenes get square
//! or linear grids rather than a handful of cells. The cell count is capped and the resolution
//! lowered until the references fit a budget, so memory stays linear in N whatever the input.
//! Storage is CSR: per-cell offsets into one flat primitive list. Traversal: Amanatides & Woo
//! ("A fast voxel traversal algorithm for ray tracing", 1987) from the ray's entry point, with
//! a per-query mailbox; cell boundaries are recomputed from the origin at each step (no drift),
//! and the search stops only when the best hit lies before the next cell (padded by
//! `kdtree::query::slack`).

use super::kdtree::query::{slab, slack, Mailbox};
use crate::math::{Aabb, Ray, Vec3};

/// Cells per primitive along one axis of a cubic scene (Cleary & Wyvill's λ).
const LAMBDA: f64 = 3.0;
/// At most this many cells (64 MiB of offsets)...
const MAX_CELLS: u64 = 1 << 24;
/// ...and this many along one axis.
const MAX_AXIS: u64 = 1 << 12;
/// References per primitive, in all; the resolution is lowered until they fit.
const REF_BUDGET: u64 = 16;
/// Primitives are added to cells within this fraction of a cell of their bounds, so that
/// rounding in the cell index of a bound or in the DDA's boundary crossings never leaves a
/// primitive out of a cell the ray passes through.
const EXPAND: f64 = 1e-3;

/// A uniform grid over primitives known by their bounds.
#[derive(Clone, Debug)]
pub struct UniformGrid {
    bounds: Aabb,
    res: [u32; 3],
    /// Cell size along each axis (0 on an axis with one cell of zero extent).
    cell: Vec3,
    /// Cells per unit length (0 where there is one cell).
    inv_cell: Vec3,
    /// Cell `i` holds `prims[offsets[i]..offsets[i + 1]]`, `i = x + nx (y + ny z)`.
    offsets: Vec<u32>,
    prims: Vec<u32>,
}

impl Default for UniformGrid {
    fn default() -> Self {
        UniformGrid::build(&[])
    }
}

/// Cell index range `[lo, hi]` along each axis that a box touches, widened by [`EXPAND`].
fn cell_range(b: &Aabb, min: [f64; 3], inv: [f64; 3], res: [u32; 3]) -> [(u32, u32); 3] {
    [0, 1, 2].map(|a| {
        let top = (res[a] - 1) as f64;
        let lo = ((b.min[a] as f64 - min[a]) * inv[a] - EXPAND).floor();
        let hi = ((b.max[a] as f64 - min[a]) * inv[a] + EXPAND).floor();
        (lo.clamp(0.0, top) as u32, hi.clamp(0.0, top) as u32)
    })
}

/// Total references at resolution `res`, or `None` once past `budget`.
fn count_refs(
    boxes: &[Aabb],
    min: [f64; 3],
    ext: [f64; 3],
    res: [u32; 3],
    budget: u64,
) -> Option<u64> {
    let inv = inverse_cell(ext, res);
    let mut total = 0u64;
    for b in boxes {
        let r = cell_range(b, min, inv, res);
        total += r
            .iter()
            .map(|&(lo, hi)| (hi - lo + 1) as u64)
            .product::<u64>();
        if total > budget {
            return None;
        }
    }
    Some(total)
}

fn inverse_cell(ext: [f64; 3], res: [u32; 3]) -> [f64; 3] {
    [0, 1, 2].map(|a| {
        if ext[a] > 0.0 {
            res[a] as f64 / ext[a]
        } else {
            0.0
        }
    })
}

/// Cleary & Wyvill resolution for `n` primitives in a box with extents `ext`: cubic cells of
/// side `w`, `λ^k n` of them over the `k` axes not thinner than a cell.
fn initial_resolution(ext: [f64; 3], n: usize) -> [u32; 3] {
    let mut sorted = ext;
    sorted.sort_by(|a, b| b.total_cmp(a));
    let mut w = 0.0;
    for k in (1..=3).rev() {
        let dims = &sorted[..k];
        if dims[k - 1] <= 0.0 {
            continue;
        }
        let cells = LAMBDA.powi(k as i32) * n as f64;
        w = (dims.iter().product::<f64>() / cells).powf(1.0 / k as f64);
        // Every axis kept is at least a cell thick: done.
        if dims[k - 1] >= w {
            break;
        }
    }
    ext.map(|e| {
        if w > 0.0 && e > 0.0 {
            (e / w).round().clamp(1.0, MAX_AXIS as f64) as u32
        } else {
            1
        }
    })
}

/// Lowers `res` until it has at most `max_cells` cells and `budget` references (or is one
/// cell, which holds `n <= budget`). Each round divides every axis by at least 1.25.
fn fit_resolution(
    boxes: &[Aabb],
    min: [f64; 3],
    ext: [f64; 3],
    mut res: [u32; 3],
    budget: u64,
    max_cells: u64,
) -> [u32; 3] {
    loop {
        let cells: u64 = res.iter().map(|&r| r as u64).product();
        if cells == 1 {
            return res;
        }
        let over = if cells > max_cells {
            cells as f64 / max_cells as f64
        } else if count_refs(boxes, min, ext, res, budget).is_some() {
            return res;
        } else {
            2.0
        };
        let f = over.cbrt().max(1.25);
        res = res.map(|r| ((r as f64 / f).floor() as u32).max(1));
    }
}

impl UniformGrid {
    /// Builds over the primitives with valid bounds ([`super::valid_bounds`]); others are
    /// left out (they cannot be hit).
    pub fn build(bounds: &[Aabb]) -> Self {
        let ids: Vec<u32> = (0..bounds.len() as u32)
            .filter(|&i| super::valid_bounds(&bounds[i as usize]))
            .collect();
        let boxes: Vec<Aabb> = ids.iter().map(|&i| bounds[i as usize]).collect();
        let all = boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(b));
        if boxes.is_empty() {
            return UniformGrid {
                bounds: all,
                res: [1; 3],
                cell: Vec3::ZERO,
                inv_cell: Vec3::ZERO,
                offsets: vec![0, 0],
                prims: Vec::new(),
            };
        }
        let min = [0, 1, 2].map(|a| all.min[a] as f64);
        // Extents in f64 (exact for finite f32 bounds); an axis whose f32 extent overflows
        // keeps one cell, so the f32 traversal never sees an infinite cell size.
        let ext = [0, 1, 2].map(|a| {
            if (all.max[a] - all.min[a]).is_finite() {
                all.max[a] as f64 - min[a]
            } else {
                0.0
            }
        });
        let n = boxes.len() as u64;
        let budget = (n * REF_BUDGET).min(u32::MAX as u64);
        let res = fit_resolution(
            &boxes,
            min,
            ext,
            initial_resolution(ext, boxes.len()),
            budget,
            MAX_CELLS,
        );
        let inv = inverse_cell(ext, res);
        let cells = res.iter().map(|&r| r as usize).product::<usize>();
        let cell_of = |x: u32, y: u32, z: u32| {
            x as usize + res[0] as usize * (y as usize + res[1] as usize * z as usize)
        };
        // Counting sort into CSR: count, prefix-sum to ends, then fill downwards from the ends
        // (in reverse so each cell lists its primitives in increasing order).
        let mut offsets = vec![0u32; cells + 1];
        let ranges: Vec<[(u32, u32); 3]> =
            boxes.iter().map(|b| cell_range(b, min, inv, res)).collect();
        for r in &ranges {
            for z in r[2].0..=r[2].1 {
                for y in r[1].0..=r[1].1 {
                    for x in r[0].0..=r[0].1 {
                        offsets[cell_of(x, y, z) + 1] += 1;
                    }
                }
            }
        }
        for i in 0..cells {
            offsets[i + 1] += offsets[i];
        }
        let mut prims = vec![0u32; offsets[cells] as usize];
        let mut ends = offsets[1..].to_vec();
        for (r, &id) in ranges.iter().zip(&ids).rev() {
            for z in r[2].0..=r[2].1 {
                for y in r[1].0..=r[1].1 {
                    for x in r[0].0..=r[0].1 {
                        let e = &mut ends[cell_of(x, y, z)];
                        *e -= 1;
                        prims[*e as usize] = id;
                    }
                }
            }
        }
        let cell = Vec3::from_array([0, 1, 2].map(|a| (ext[a] / res[a] as f64) as f32));
        UniformGrid {
            bounds: all,
            res,
            cell,
            inv_cell: Vec3::from_array(inv.map(|i| i as f32)),
            offsets,
            prims,
        }
    }

    /// Bounds of all primitives.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Cells along each axis.
    pub fn resolution(&self) -> [u32; 3] {
        self.res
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
        (self.offsets.capacity() + self.prims.capacity()) * 4
    }

    /// 3D-DDA through the cells, shared by both queries. `leaf_prim(prim, limit)` tests one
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
        let (near, far) = slab(self.bounds.min, self.bounds.max, ray.origin, inv);
        let t_start = near.max(ray.t_min);
        if t_start - pad > far.min(*limit) + pad {
            return false;
        }
        let mut mailbox = Mailbox::new();
        if !(pad.is_finite() && t_start.is_finite()) {
            // Rounding cannot be bounded (zero direction, overflow): test every primitive.
            for &p in &self.prims {
                if !mailbox.seen(p) && leaf_prim(p, limit) {
                    return true;
                }
            }
            return false;
        }
        // Per-axis constants as arrays: indexing a Vec3 by a runtime axis is a match.
        let (o, inv) = (ray.origin.to_array(), inv.to_array());
        let (lo, w) = (self.bounds.min.to_array(), self.cell.to_array());
        let res = self.res.map(|r| r as i32);
        let stride = [1, res[0] as isize, res[0] as isize * res[1] as isize];
        // Recomputed from the origin at every step, so no error accumulates.
        let boundary = |a: usize, k: i32| (lo[a] + k as f32 * w[a] - o[a]) * inv[a];
        // Start in the cell holding the entry point (clamped: it may round just outside).
        let entry = ray.at(t_start).to_array();
        let inv_cell = self.inv_cell.to_array();
        let mut cell = [0i32; 3];
        let mut step = [0i32; 3];
        let mut next = [f32::INFINITY; 3];
        for a in 0..3 {
            // `as` saturates (and maps NaN to 0), so any entry point gives a valid cell.
            cell[a] = (((entry[a] - lo[a]) * inv_cell[a]).floor() as i32).clamp(0, res[a] - 1);
            let d = ray.dir[a];
            if res[a] > 1 && d != 0.0 && inv[a].is_finite() {
                step[a] = if d > 0.0 { 1 } else { -1 };
                next[a] = boundary(a, cell[a] + (d > 0.0) as i32);
            }
        }
        let mut idx = (0..3).map(|a| cell[a] as isize * stride[a]).sum::<isize>();
        loop {
            let (s, e) = (self.offsets[idx as usize], self.offsets[idx as usize + 1]);
            for &p in &self.prims[s as usize..e as usize] {
                if !mailbox.seen(p) && leaf_prim(p, limit) {
                    return true;
                }
            }
            // The cell is left where the ray first crosses one of its boundaries.
            let a = if next[0] <= next[1] && next[0] <= next[2] {
                0
            } else if next[1] <= next[2] {
                1
            } else {
                2
            };
            let t_exit = next[a];
            // Everything further on hits at or after t_exit - pad: done once that is past the
            // best hit (or t_max). Infinite: no boundary ahead, the ray leaves the grid here.
            if !(t_exit - pad <= *limit && t_exit < f32::INFINITY) {
                return false;
            }
            cell[a] += step[a];
            if cell[a] < 0 || cell[a] >= res[a] {
                return false;
            }
            idx += step[a] as isize * stride[a];
            next[a] = boundary(a, cell[a] + (step[a] > 0) as i32);
        }
    }
}

impl super::LeafWalk for UniformGrid {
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

    conformance::suite!(
        UniformGrid,
        pathological_bytes = 4 * (REF_BUDGET as usize + 2) + 8
    );

    #[test]
    fn resolution_follows_the_primitive_count_and_shape() {
        // A cube of 1000 primitives: about 3 * 10 = 30 cells per axis.
        let cube = [1.0, 1.0, 1.0];
        assert_eq!(initial_resolution(cube, 1000), [30; 3]);
        // Flat: a square grid of about 9 N cells; a segment: 3 N cells.
        let flat = initial_resolution([2.0, 1.0, 0.0], 1000);
        assert_eq!(flat[2], 1);
        assert!((flat[0] * flat[1]).abs_diff(9000) < 600, "{flat:?}");
        assert_eq!(initial_resolution([0.0, 5.0, 0.0], 100), [1, 300, 1]);
        assert_eq!(initial_resolution([0.0; 3], 100), [1; 3]);
        // Thin: the thin axis gets one cell, the others share the count.
        let thin = initial_resolution([1.0, 1.0, 1e-4], 1000);
        assert_eq!(thin[2], 1);
    }

    #[test]
    fn cells_and_references_are_capped() {
        let mut rng = crate::sampling::Pcg32::new(3, 3);
        let mut boxes: Vec<Aabb> = (0..2000)
            .map(|_| {
                let p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
                Aabb::from_points(p, p + 0.001)
            })
            .collect();
        let (min, ext) = ([0.0; 3], [1.001; 3]);
        let res = initial_resolution(ext, boxes.len());
        let cells = |r: [u32; 3]| r.iter().map(|&r| r as u64).product::<u64>();
        assert!(cells(res) > 50_000);
        // The cell cap alone.
        let capped = fit_resolution(&boxes, min, ext, res, u64::MAX, 1000);
        assert!(cells(capped) <= 1000 && cells(capped) > 300, "{capped:?}");
        // The reference cap: one box over everything would add a reference to every cell.
        boxes.push(Aabb::from_points(Vec3::ZERO, Vec3::splat(1.001)));
        let budget = 4 * boxes.len() as u64;
        let fitted = fit_resolution(&boxes, min, ext, res, budget, MAX_CELLS);
        let refs = count_refs(&boxes, min, ext, fitted, u64::MAX).unwrap();
        assert!(refs <= budget && cells(fitted) > 1000, "{fitted:?}: {refs}");
        let g = UniformGrid::build(&boxes);
        assert!(g.prims.len() as u64 <= REF_BUDGET * boxes.len() as u64);
    }
}
