//! A binary bounding volume hierarchy, built with binned SAH (Wald 2007) and traversed
//! front-to-back with a fixed stack.

use crate::math::{Aabb, Ray, Vec3};

/// One node, 32 bytes: a box and either two children (`count == 0`, children at `first` and
/// `first + 1`) or a leaf of `count` primitives starting at `first` in [`Bvh::prim_indices`].
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct BvhNode {
    /// Box lower corner.
    pub min: Vec3,
    /// First child or first primitive.
    pub first: u32,
    /// Box upper corner.
    pub max: Vec3,
    /// Primitive count; 0 for an interior node.
    pub count: u32,
}

const _: () = assert!(std::mem::size_of::<BvhNode>() == 32);

/// The hierarchy: nodes (root at 0) and the primitive order that leaves index into.
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    /// Nodes, root first.
    pub nodes: Vec<BvhNode>,
    /// Original primitive index for each leaf slot.
    pub prim_indices: Vec<u32>,
}

const BINS: usize = 16;
const MAX_LEAF: usize = 8;
/// Cost of one box test relative to one primitive test, for the SAH.
const TRAVERSAL_COST: f32 = 1.0;
/// Below this depth splits are SAH-driven; beyond it they are median splits, so the depth of
/// any tree is at most `SAH_DEPTH + 32` and fits the traversal stack.
const SAH_DEPTH: usize = 64;
const STACK_SIZE: usize = SAH_DEPTH + 40;

struct BuildItem {
    bounds: Aabb,
    centroid: Vec3,
}

impl Bvh {
    /// Builds over primitives with the given bounds. Primitives with empty or non-finite
    /// bounds are left out (they cannot be hit).
    pub fn build(bounds: &[Aabb]) -> Bvh {
        let items: Vec<BuildItem> = bounds
            .iter()
            .map(|b| BuildItem {
                bounds: *b,
                centroid: b.center(),
            })
            .collect();
        let mut indices: Vec<u32> = (0..bounds.len() as u32)
            .filter(|&i| super::valid_bounds(&bounds[i as usize]))
            .collect();
        let mut nodes = Vec::with_capacity(2 * indices.len().max(1));
        if indices.is_empty() {
            // A leaf with no primitives in an empty box: no ray finds anything.
            nodes.push(BvhNode {
                min: Vec3::INFINITY,
                first: 0,
                max: Vec3::NEG_INFINITY,
                count: 0,
            });
            return Bvh {
                nodes,
                prim_indices: indices,
            };
        }
        nodes.push(BvhNode {
            min: Vec3::ZERO,
            first: 0,
            max: Vec3::ZERO,
            count: 0,
        });
        let n = indices.len();
        build_node(&items, &mut indices, 0, 0, n, 0, &mut nodes);
        Bvh {
            nodes,
            prim_indices: indices,
        }
    }

    /// Bounds of everything in the hierarchy.
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |n| Aabb {
            min: n.min,
            max: n.max,
        })
    }

    /// Visits leaves front to back, calling `test(prim, t_max)` for each primitive; `test`
    /// returns a hit parameter below `t_max` to shrink the search. Returns the nearest
    /// primitive and what `test` returned for it.
    #[inline]
    pub fn closest<H: Copy>(
        &self,
        ray: &Ray,
        mut test: impl FnMut(u32, f32) -> Option<(f32, H)>,
    ) -> Option<(u32, f32, H)> {
        let mut best: Option<(u32, f32, H)> = None;
        let mut t_max = ray.t_max;
        self.walk(ray, &mut t_max, |prim, t_max| {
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

    /// True as soon as `test(prim, t_max)` reports any hit.
    #[inline]
    pub fn any(&self, ray: &Ray, mut test: impl FnMut(u32, f32) -> bool) -> bool {
        let mut t_max = ray.t_max;
        self.walk(ray, &mut t_max, |prim, t_max| test(prim, *t_max))
    }

    /// The traversal shared by both queries; `leaf_prim` returns true to stop.
    #[inline]
    fn walk(
        &self,
        ray: &Ray,
        t_max: &mut f32,
        mut leaf_prim: impl FnMut(u32, &mut f32) -> bool,
    ) -> bool {
        if self.prim_indices.is_empty() {
            return false;
        }
        let inv_dir = ray.dir.recip();
        let mut stack = [0u32; STACK_SIZE];
        let mut sp = 0usize;
        let root = &self.nodes[0];
        let mut r = *ray;
        if box_entry(root, &r, inv_dir).is_none() {
            return false;
        }
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            if n.count > 0 {
                for slot in n.first..n.first + n.count {
                    if leaf_prim(self.prim_indices[slot as usize], t_max) {
                        return true;
                    }
                }
            } else {
                r.t_max = *t_max;
                let (l, rc) = (n.first, n.first + 1);
                let tl = box_entry(&self.nodes[l as usize], &r, inv_dir);
                let tr = box_entry(&self.nodes[rc as usize], &r, inv_dir);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (l, rc) } else { (rc, l) };
                        stack[sp] = far;
                        sp += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = rc;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop, skipping nodes that the shrunken range now excludes lazily at their visit.
            if sp == 0 {
                return false;
            }
            sp -= 1;
            node = stack[sp];
        }
    }
}

#[inline]
fn box_entry(n: &BvhNode, ray: &Ray, inv_dir: Vec3) -> Option<f32> {
    Aabb {
        min: n.min,
        max: n.max,
    }
    .intersect(ray, inv_dir)
    .map(|(t0, _)| t0)
}

fn range_bounds(items: &[BuildItem], idx: &[u32]) -> (Aabb, Aabb) {
    let mut b = Aabb::EMPTY;
    let mut c = Aabb::EMPTY;
    for &i in idx {
        b = b.union(&items[i as usize].bounds);
        c = c.grow(items[i as usize].centroid);
    }
    (b, c)
}

/// Builds the subtree for `indices[start..end]` into `nodes[node]`, recursing on children.
/// Every split puts at least one primitive on each side; past [`SAH_DEPTH`] splits are at the
/// median, which bounds the depth.
fn build_node(
    items: &[BuildItem],
    indices: &mut [u32],
    node: usize,
    start: usize,
    end: usize,
    depth: usize,
    nodes: &mut Vec<BvhNode>,
) {
    let (bounds, centroids) = range_bounds(items, &indices[start..end]);
    let count = end - start;
    let make_leaf = |nodes: &mut Vec<BvhNode>| {
        nodes[node] = BvhNode {
            min: bounds.min,
            first: start as u32,
            max: bounds.max,
            count: count as u32,
        };
    };
    if count <= 1 {
        return make_leaf(nodes);
    }
    let axis = centroids.largest_axis();
    let extent = centroids.diagonal()[axis];
    let mid = if depth >= SAH_DEPTH {
        start + median_split(items, &mut indices[start..end], axis)
    } else if extent > 0.0 {
        match sah_split(
            items,
            &mut indices[start..end],
            axis,
            centroids.min[axis],
            extent,
            &bounds,
        ) {
            Some(m) => start + m,
            None if count <= MAX_LEAF => return make_leaf(nodes),
            None => median_split(items, &mut indices[start..end], axis) + start,
        }
    } else if count <= MAX_LEAF {
        return make_leaf(nodes);
    } else {
        // All centroids coincide: any split is as good; halve to bound leaf size.
        start + count / 2
    };
    let first = nodes.len();
    let placeholder = BvhNode {
        min: Vec3::ZERO,
        first: 0,
        max: Vec3::ZERO,
        count: 0,
    };
    nodes.push(placeholder);
    nodes.push(placeholder);
    nodes[node] = BvhNode {
        min: bounds.min,
        first: first as u32,
        max: bounds.max,
        count: 0,
    };
    build_node(items, indices, first, start, mid, depth + 1, nodes);
    build_node(items, indices, first + 1, mid, end, depth + 1, nodes);
}

/// Binned SAH: returns the split position within `idx` after partitioning, or `None` when a
/// leaf is cheaper (and small enough).
fn sah_split(
    items: &[BuildItem],
    idx: &mut [u32],
    axis: usize,
    cmin: f32,
    extent: f32,
    bounds: &Aabb,
) -> Option<usize> {
    let scale = BINS as f32 / extent;
    let bin_of = |i: u32| -> usize {
        let c = items[i as usize].centroid[axis];
        (((c - cmin) * scale) as usize).min(BINS - 1)
    };
    let mut bin_box = [Aabb::EMPTY; BINS];
    let mut bin_count = [0usize; BINS];
    for &i in idx.iter() {
        let b = bin_of(i);
        bin_box[b] = bin_box[b].union(&items[i as usize].bounds);
        bin_count[b] += 1;
    }
    // Sweep from the right to get the area and count of every right part.
    let mut right_area = [0.0f32; BINS];
    let mut right_count = [0usize; BINS];
    let (mut acc, mut n) = (Aabb::EMPTY, 0);
    for b in (1..BINS).rev() {
        acc = acc.union(&bin_box[b]);
        n += bin_count[b];
        right_area[b] = acc.area();
        right_count[b] = n;
    }
    let (mut acc, mut n) = (Aabb::EMPTY, 0);
    let mut best = (f32::INFINITY, 0usize);
    for b in 0..BINS - 1 {
        acc = acc.union(&bin_box[b]);
        n += bin_count[b];
        let (nl, nr) = (n, right_count[b + 1]);
        if nl == 0 || nr == 0 {
            continue;
        }
        let cost = acc.area() * nl as f32 + right_area[b + 1] * nr as f32;
        if cost < best.0 {
            best = (cost, b);
        }
    }
    let parent_area = bounds.area().max(f32::MIN_POSITIVE);
    let split_cost = TRAVERSAL_COST + best.0 / parent_area;
    let leaf_cost = idx.len() as f32;
    if !best.0.is_finite() || (split_cost >= leaf_cost && idx.len() <= MAX_LEAF) {
        return None;
    }
    let split_bin = best.1;
    let mid = partition(idx, |i| bin_of(i) <= split_bin);
    (mid > 0 && mid < idx.len()).then_some(mid)
}

fn median_split(items: &[BuildItem], idx: &mut [u32], axis: usize) -> usize {
    let mid = idx.len() / 2;
    idx.select_nth_unstable_by(mid, |&a, &b| {
        items[a as usize].centroid[axis].total_cmp(&items[b as usize].centroid[axis])
    });
    mid
}

/// In-place partition; returns the number of elements for which `pred` holds.
fn partition(idx: &mut [u32], pred: impl Fn(u32) -> bool) -> usize {
    let mut first = 0;
    for i in 0..idx.len() {
        if pred(idx[i]) {
            idx.swap(first, i);
            first += 1;
        }
    }
    first
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    fn random_boxes(n: usize, rng: &mut Pcg32) -> Vec<Aabb> {
        (0..n)
            .map(|_| {
                let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
                let e = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 0.3;
                Aabb::from_points(c - e, c + e)
            })
            .collect()
    }

    fn check_node(bvh: &Bvh, boxes: &[Aabb], node: usize, seen: &mut [u32]) {
        let n = &bvh.nodes[node];
        let nb = Aabb {
            min: n.min,
            max: n.max,
        };
        if n.count > 0 {
            for s in n.first..n.first + n.count {
                let p = bvh.prim_indices[s as usize] as usize;
                seen[p] += 1;
                assert_eq!(nb.union(&boxes[p]), nb, "leaf box contains its primitives");
            }
        } else {
            for c in [n.first as usize, n.first as usize + 1] {
                let cb = Aabb {
                    min: bvh.nodes[c].min,
                    max: bvh.nodes[c].max,
                };
                assert_eq!(nb.union(&cb), nb, "parent box contains child");
                check_node(bvh, boxes, c, seen);
            }
        }
    }

    #[test]
    fn every_primitive_in_exactly_one_leaf_and_boxes_nest() {
        let mut rng = Pcg32::new(7, 0);
        for n in [1, 2, 3, 17, 1000] {
            let boxes = random_boxes(n, &mut rng);
            let bvh = Bvh::build(&boxes);
            let mut seen = vec![0u32; n];
            check_node(&bvh, &boxes, 0, &mut seen);
            assert!(seen.iter().all(|&c| c == 1));
        }
    }

    #[test]
    fn coincident_primitives_still_build_bounded_leaves() {
        let boxes = vec![Aabb::from_points(Vec3::ZERO, Vec3::ONE); 100];
        let bvh = Bvh::build(&boxes);
        assert!(bvh.nodes.iter().all(|n| n.count as usize <= MAX_LEAF));
    }

    #[test]
    fn closest_matches_brute_force_on_boxes() {
        let mut rng = Pcg32::new(3, 1);
        let boxes = random_boxes(500, &mut rng);
        let bvh = Bvh::build(&boxes);
        for _ in 0..2000 {
            let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 12.0 - 1.0;
            let d = Vec3::new(
                rng.next_f32() - 0.5,
                rng.next_f32() - 0.5,
                rng.next_f32() - 0.5,
            );
            let ray = Ray::new(o, d);
            let inv = d.recip();
            let test = |p: u32, tmax: f32| {
                boxes[p as usize]
                    .intersect(&Ray { t_max: tmax, ..ray }, inv)
                    .map(|(t0, _)| (t0, ()))
            };
            let got = bvh.closest(&ray, test).map(|h| h.1);
            let want = (0..boxes.len() as u32)
                .filter_map(|p| test(p, f32::INFINITY))
                .map(|h| h.0);
            let want = want.fold(None, |a: Option<f32>, t| Some(a.map_or(t, |a| a.min(t))));
            assert_eq!(got, want);
            assert_eq!(bvh.any(&ray, |p, tm| test(p, tm).is_some()), want.is_some());
        }
    }

    #[test]
    fn empty_input_gives_a_bvh_no_ray_hits() {
        let bvh = Bvh::build(&[]);
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        assert!(bvh.closest(&ray, |_, _| Some((1.0, ()))).is_none());
        assert!(bvh.bounds().is_empty());
    }
}
