//! Parallel binned-SAH builder of a binary BVH (Wald 2007), the first stage of the wide BVH.
//!
//! Primitive references (box + id, 32 bytes) are partitioned in place. Each subtree owns a
//! disjoint slice of the reference array and of a node array preallocated at `2n - 1` slots,
//! so the two halves of every split are built in parallel with `rayon::join` and no locking;
//! the binary tree is temporary (it is collapsed into the wide one), so unused slots are fine.

use crate::math::{Aabb, Vec3};
use glam::Vec4;
use rayon::prelude::*;

/// A primitive reference: its bounds as two SIMD vectors, the id in the lower corner's fourth
/// lane (as raw bits), 32 bytes.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct PrimRef {
    min: Vec4,
    max: Vec4,
}

const _: () = assert!(std::mem::size_of::<PrimRef>() == 32);

impl PrimRef {
    /// A reference to primitive `id` with bounds `b`.
    pub fn new(b: &Aabb, id: u32) -> Self {
        PrimRef {
            min: b.min.extend(f32::from_bits(id)),
            max: b.max.extend(0.0),
        }
    }

    /// The primitive id.
    #[inline]
    pub fn id(&self) -> u32 {
        self.min.w.to_bits()
    }

    /// The reference's bounds.
    pub fn aabb(&self) -> Aabb {
        Aabb {
            min: self.min.truncate(),
            max: self.max.truncate(),
        }
    }

    #[inline]
    fn centroid(&self) -> Vec3 {
        ((self.min + self.max) * 0.5).truncate()
    }
}

/// A box in SIMD form for binning (the fourth lane is ignored).
#[derive(Clone, Copy, Debug)]
struct Box4 {
    min: Vec4,
    max: Vec4,
}

impl Box4 {
    const EMPTY: Box4 = Box4 {
        min: Vec4::INFINITY,
        max: Vec4::NEG_INFINITY,
    };

    #[inline(always)]
    fn union(&self, o: &Box4) -> Box4 {
        Box4 {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    #[inline(always)]
    fn grow(&self, p: Vec4) -> Box4 {
        Box4 {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    #[inline(always)]
    fn aabb(&self) -> Aabb {
        Aabb {
            min: self.min.truncate(),
            max: self.max.truncate(),
        }
    }

    #[inline(always)]
    fn area(&self) -> f32 {
        self.aabb().area()
    }
}

/// A node of the temporary binary tree. `repr(C, u32)` with `Unused` first, so that all-zero
/// bytes are an unused slot (see [`unused_slots`]).
#[derive(Clone, Copy, Debug)]
#[repr(C, u32)]
pub enum BinaryNode {
    /// A slot no node uses.
    Unused,
    /// Children at these slots.
    Inner {
        /// Bounds of everything below.
        bounds: Aabb,
        /// Left child slot.
        left: u32,
        /// Right child slot.
        right: u32,
        /// References below.
        count: u32,
    },
    /// References `first..first + count` of [`BinaryBvh::refs`].
    Leaf {
        /// Bounds of the primitives.
        bounds: Aabb,
        /// First reference.
        first: u32,
        /// Reference count.
        count: u32,
    },
}

impl BinaryNode {
    /// The node's bounds (empty for unused slots).
    pub fn bounds(&self) -> Aabb {
        match self {
            BinaryNode::Unused => Aabb::EMPTY,
            BinaryNode::Inner { bounds, .. } | BinaryNode::Leaf { bounds, .. } => *bounds,
        }
    }

    /// References below the node (0 for unused slots).
    pub fn count(&self) -> u32 {
        match self {
            BinaryNode::Unused => 0,
            BinaryNode::Inner { count, .. } | BinaryNode::Leaf { count, .. } => *count,
        }
    }
}

/// `len` unused slots in zeroed memory: the allocator hands large zeroed blocks over as fresh
/// pages, so they are faulted in by the threads that build into them rather than written here.
fn unused_slots(len: usize) -> Vec<BinaryNode> {
    if len == 0 {
        return Vec::new();
    }
    let layout = std::alloc::Layout::array::<BinaryNode>(len).expect("node array size overflows");
    // SAFETY: the layout has a non-zero size; `BinaryNode` is `repr(C, u32)` with `Unused` as
    // tag 0, so zeroed memory holds `len` valid `Unused` values, and the block comes from the
    // global allocator with the layout of a `Vec<BinaryNode>` of capacity `len`.
    unsafe {
        let ptr = std::alloc::alloc_zeroed(layout).cast::<BinaryNode>();
        if ptr.is_null() {
            std::alloc::handle_alloc_error(layout);
        }
        Vec::from_raw_parts(ptr, len, len)
    }
}

/// How to weigh the SAH and where to stop.
#[derive(Clone, Copy, Debug)]
pub struct BuildConfig {
    /// Largest leaf.
    pub max_leaf: usize,
    /// Primitives are tested in blocks of this many (4 for SIMD triangle packets), so a leaf
    /// of n costs ceil(n / block).
    pub block: usize,
    /// Cost of a node visit relative to a block test.
    pub traversal_cost: f32,
}

/// The binary tree: root at slot 0, and the references in leaf order.
#[derive(Debug)]
pub struct BinaryBvh {
    /// Node slots (some unused).
    pub nodes: Vec<BinaryNode>,
    /// References, ordered so that each leaf's are contiguous.
    pub refs: Vec<PrimRef>,
}

const BINS: usize = 32;
/// Below this depth splits are SAH-driven; beyond it they are median splits, so depth stays
/// bounded (by SAH_DEPTH + 32) whatever the input.
pub const SAH_DEPTH: usize = 48;
/// Subtrees smaller than this are built on the current thread.
const PARALLEL_MIN: usize = 4096;
/// Nodes at least this large are binned in parallel chunks.
const PARALLEL_BINNING_MIN: usize = 32 * 1024;

impl BinaryBvh {
    /// Builds over `bounds`; invalid bounds (empty, non-finite) are left out.
    pub fn build(bounds: &[Aabb], config: BuildConfig) -> BinaryBvh {
        let refs: Vec<PrimRef> = bounds
            .par_iter()
            .enumerate()
            .filter(|(_, b)| super::super::valid_bounds(b))
            .map(|(i, b)| PrimRef::new(b, i as u32))
            .collect();
        Self::build_refs(refs, config)
    }

    /// Builds over references (valid bounds only; several may share an id, as split
    /// triangles do).
    pub fn build_refs(mut refs: Vec<PrimRef>, config: BuildConfig) -> BinaryBvh {
        let n = refs.len();
        if n == 0 {
            return BinaryBvh {
                nodes: Vec::new(),
                refs,
            };
        }
        let mut nodes = unused_slots(2 * n - 1);
        let (b, c) = bounds_of(&refs);
        build_rec(&mut refs, 0, &mut nodes, 0, b, c, 0, &config);
        BinaryBvh { nodes, refs }
    }
}

/// Bounds and centroid bounds of `refs`.
fn bounds_of(refs: &[PrimRef]) -> (Aabb, Aabb) {
    let (mut b, mut c) = (Box4::EMPTY, Box4::EMPTY);
    for r in refs {
        b = b.union(&Box4 {
            min: r.min,
            max: r.max,
        });
        c = c.grow((r.min + r.max) * 0.5);
    }
    (b.aabb(), c.aabb())
}

#[inline]
fn blocks(n: usize, block: usize) -> f32 {
    n.div_ceil(block) as f32
}

/// Builds the subtree over `refs` (which start at `ref_offset` in the whole array) into
/// `nodes[0]` (slot `slot` overall), using `nodes[1..2n-1]` for descendants.
#[allow(clippy::too_many_arguments)]
fn build_rec(
    refs: &mut [PrimRef],
    ref_offset: usize,
    nodes: &mut [BinaryNode],
    slot: usize,
    bounds: Aabb,
    centroids: Aabb,
    depth: usize,
    config: &BuildConfig,
) {
    let n = refs.len();
    let leaf = BinaryNode::Leaf {
        bounds,
        first: ref_offset as u32,
        count: n as u32,
    };
    if n == 1 {
        nodes[0] = leaf;
        return;
    }
    let Some(Split {
        mid,
        left: (lb, lc),
        right: (rb, rc),
    }) = choose_split(refs, bounds, centroids, depth, config)
    else {
        nodes[0] = leaf;
        return;
    };
    let (left_refs, right_refs) = refs.split_at_mut(mid);
    let (this, rest) = nodes.split_at_mut(1);
    let (left_nodes, right_nodes) = rest.split_at_mut(2 * mid - 1);
    let (left_slot, right_slot) = (slot + 1, slot + 2 * mid);
    this[0] = BinaryNode::Inner {
        bounds,
        left: left_slot as u32,
        right: right_slot as u32,
        count: n as u32,
    };
    let roff = ref_offset + mid;
    let d = depth + 1;
    if n >= PARALLEL_MIN {
        rayon::join(
            || {
                build_rec(
                    left_refs, ref_offset, left_nodes, left_slot, lb, lc, d, config,
                )
            },
            || build_rec(right_refs, roff, right_nodes, right_slot, rb, rc, d, config),
        );
    } else {
        build_rec(
            left_refs, ref_offset, left_nodes, left_slot, lb, lc, d, config,
        );
        build_rec(right_refs, roff, right_nodes, right_slot, rb, rc, d, config);
    }
}

/// A chosen split: position in the (partitioned) references, and the bounds and centroid
/// bounds of each side.
struct Split {
    mid: usize,
    left: (Aabb, Aabb),
    right: (Aabb, Aabb),
}

/// Per-axis bins: primitive bounds, centroid bounds and counts.
#[derive(Clone)]
struct Bins<const B: usize> {
    boxes: [[Box4; B]; 3],
    centroids: [[Box4; B]; 3],
    counts: [[u32; B]; 3],
}

impl<const B: usize> Bins<B> {
    fn new() -> Self {
        Bins {
            boxes: [[Box4::EMPTY; B]; 3],
            centroids: [[Box4::EMPTY; B]; 3],
            counts: [[0; B]; 3],
        }
    }

    /// Bins `refs` on all three axes at once (Wald 2007; Embree does the same).
    fn fill(&mut self, refs: &[PrimRef], cmin: Vec4, scale: Vec4) {
        for r in refs {
            let c = (r.min + r.max) * 0.5;
            let f = ((c - cmin) * scale)
                .min(Vec4::splat(B as f32 - 1.0))
                .max(Vec4::ZERO);
            let rb = Box4 {
                min: r.min,
                max: r.max,
            };
            // SAFETY: `f` is clamped to [0, B - 1] and not NaN (finite centroids and scale).
            let idx = unsafe {
                [
                    f.x.to_int_unchecked::<usize>(),
                    f.y.to_int_unchecked(),
                    f.z.to_int_unchecked(),
                ]
            };
            for (axis, &b) in idx.iter().enumerate() {
                self.boxes[axis][b] = self.boxes[axis][b].union(&rb);
                self.centroids[axis][b] = self.centroids[axis][b].grow(c);
                self.counts[axis][b] += 1;
            }
        }
    }

    fn merge(mut self, o: &Bins<B>) -> Bins<B> {
        for a in 0..3 {
            for b in 0..B {
                self.boxes[a][b] = self.boxes[a][b].union(&o.boxes[a][b]);
                self.centroids[a][b] = self.centroids[a][b].union(&o.centroids[a][b]);
                self.counts[a][b] += o.counts[a][b];
            }
        }
        self
    }

    /// Bounds and centroid bounds of bins `range` on `axis`.
    fn side(&self, axis: usize, range: std::ops::Range<usize>) -> (Aabb, Aabb) {
        let mut b = Box4::EMPTY;
        let mut c = Box4::EMPTY;
        for i in range {
            b = b.union(&self.boxes[axis][i]);
            c = c.union(&self.centroids[axis][i]);
        }
        (b.aabb(), c.aabb())
    }
}

fn choose_split(
    refs: &mut [PrimRef],
    bounds: Aabb,
    centroids: Aabb,
    depth: usize,
    config: &BuildConfig,
) -> Option<Split> {
    // Fewer bins for small nodes: clearing 32 bins per node would cost more than binning.
    if refs.len() < 256 {
        binned_split::<8>(refs, bounds, centroids, depth, config)
    } else {
        binned_split::<BINS>(refs, bounds, centroids, depth, config)
    }
}

fn binned_split<const B: usize>(
    refs: &mut [PrimRef],
    bounds: Aabb,
    centroids: Aabb,
    depth: usize,
    config: &BuildConfig,
) -> Option<Split> {
    let n = refs.len();
    let extent = centroids.diagonal();
    if depth >= SAH_DEPTH || !(extent.max_element() > 0.0) {
        if n <= config.max_leaf {
            return None;
        }
        // Coincident centroids or too deep: halve by position along the widest axis.
        return Some(median_split(refs, centroids.largest_axis()));
    }
    let scale = Vec3::select(
        extent.cmpgt(Vec3::ZERO),
        Vec3::splat(B as f32) / extent,
        Vec3::ZERO,
    );
    let (cmin, scale4) = (centroids.min.extend(0.0), scale.extend(0.0));
    let bins = if n >= PARALLEL_BINNING_MIN {
        refs.par_chunks(8192)
            .fold(Bins::<B>::new, |mut b, chunk| {
                b.fill(chunk, cmin, scale4);
                b
            })
            .reduce(Bins::<B>::new, |a, b| a.merge(&b))
    } else {
        let mut b = Bins::<B>::new();
        b.fill(refs, cmin, scale4);
        b
    };
    let mut best = (f32::INFINITY, 0usize, usize::MAX);
    for axis in 0..3 {
        if !(extent[axis] > 0.0) {
            continue;
        }
        let (boxes, counts) = (&bins.boxes[axis], &bins.counts[axis]);
        let mut right_cost = [0.0f32; B];
        let (mut acc, mut cnt) = (Box4::EMPTY, 0usize);
        for b in (1..B).rev() {
            acc = acc.union(&boxes[b]);
            cnt += counts[b] as usize;
            right_cost[b] = acc.area() * blocks(cnt, config.block);
        }
        let (mut acc, mut cnt) = (Box4::EMPTY, 0usize);
        for b in 0..B - 1 {
            acc = acc.union(&boxes[b]);
            cnt += counts[b] as usize;
            if cnt == 0 || cnt == n {
                continue;
            }
            let cost = acc.area() * blocks(cnt, config.block) + right_cost[b + 1];
            if cost < best.0 {
                best = (cost, axis, b);
            }
        }
    }
    let area = bounds.area().max(f32::MIN_POSITIVE);
    let split_cost = config.traversal_cost + best.0 / area;
    let leaf_cost = blocks(n, config.block);
    if n <= config.max_leaf && (best.2 == usize::MAX || leaf_cost <= split_cost) {
        return None;
    }
    if best.2 == usize::MAX {
        // All centroids in one bin despite a positive extent (f32 rounding): median split.
        return Some(median_split(refs, centroids.largest_axis()));
    }
    let (axis, split_bin) = (best.1, best.2);
    let (lo, s) = (cmin[axis], scale[axis]);
    // The same arithmetic as in `fill`, so every reference goes to the side its bin is on.
    let goes_left = |r: &PrimRef| {
        let c = (r.min + r.max) * 0.5;
        (((c[axis] - lo) * s).min(B as f32 - 1.0).max(0.0) as usize) <= split_bin
    };
    let mid = partition(refs, goes_left);
    debug_assert_eq!(
        mid,
        bins.counts[axis][..=split_bin]
            .iter()
            .map(|&c| c as usize)
            .sum::<usize>()
    );
    Some(Split {
        mid,
        left: bins.side(axis, 0..split_bin + 1),
        right: bins.side(axis, split_bin + 1..B),
    })
}

/// Halves `refs` by centroid position along `axis`.
fn median_split(refs: &mut [PrimRef], axis: usize) -> Split {
    let mid = refs.len() / 2;
    refs.select_nth_unstable_by(mid, |a, b| {
        a.centroid()[axis].total_cmp(&b.centroid()[axis])
    });
    let (l, r) = refs.split_at(mid);
    Split {
        mid,
        left: bounds_of(l),
        right: bounds_of(r),
    }
}

/// In-place partition (Hoare style, unstable); returns the count satisfying `pred`.
fn partition(refs: &mut [PrimRef], pred: impl Fn(&PrimRef) -> bool) -> usize {
    let (mut i, mut j) = (0usize, refs.len());
    loop {
        while i < j && pred(&refs[i]) {
            i += 1;
        }
        while i < j && !pred(&refs[j - 1]) {
            j -= 1;
        }
        if i >= j {
            return i;
        }
        refs.swap(i, j - 1);
        i += 1;
        j -= 1;
    }
}

#[cfg(test)]
#[path = "build_tests.rs"]
mod tests;
