//! A binary space partitioning tree with arbitrary splitting planes, for study.
//!
//! Unlike the kd-tree, whose planes are axis-aligned, a node here may split along any plane,
//! in particular a primitive's own (the polygon BSP of Fuchs, Kedem & Naylor, 1980). Two
//! strategies choose the plane ([`BspSplit`]): the classic one takes the plane of a random
//! primitive in the node; the better one weighs a few primitives' planes and the three axis
//! planes at the centroid median by the surface area heuristic over the nodes' convex cells
//! (`cell.rs`), and splits only when that beats a leaf. Primitives straddling a plane are
//! referenced from both children (not clipped); a depth limit, a leaf size and a reference
//! budget bound the build on any input (`build.rs`).
//! Traversal (`traverse.rs`) walks front to back with an explicit stack, splitting the ray's
//! interval where it crosses each plane, padded by a bound on that crossing's rounding so that
//! the hits equal brute force's exactly; a mailbox skips repeated tests.

mod build;
mod cell;
mod plane;
mod traverse;

use crate::math::{Aabb, Ray, Vec3};

/// Hard depth limit, whatever N: it sizes the traversal stack.
const MAX_DEPTH: usize = 48;

/// How each node's splitting plane is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BspSplit {
    /// The plane of a primitive drawn at random from the node (for a primitive without a
    /// plane of its own, one of a few planes through its bounds' centre), as in the classic
    /// polygon BSP; split until a leaf is small. Seeded, so builds are reproducible.
    RandomPolygon,
    /// The cheapest by the surface area heuristic of a few primitives' planes and the three
    /// axis planes at the centroid median; split only when cheaper than a leaf.
    #[default]
    Best,
}

impl BspSplit {
    /// Both strategies.
    pub const ALL: [BspSplit; 2] = [BspSplit::RandomPolygon, BspSplit::Best];
}

/// The seed of builds that do not name one.
pub const DEFAULT_SEED: u64 = 0x05ee_db5b;

/// One node, 24 bytes. An interior node holds its plane `n . p = d`, the index of the child
/// in front (the child behind is the next node) and [`INTERIOR`]; a leaf holds its first
/// slot in [`Bsp`]'s primitive list and its primitive count.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
struct BspNode {
    n: [f32; 3],
    d: f32,
    link: u32,
    count: u32,
}

const _: () = assert!(std::mem::size_of::<BspNode>() == 24);

/// The `count` of an interior node (no leaf holds that many references).
const INTERIOR: u32 = u32::MAX;

impl BspNode {
    fn leaf(first: u32, count: u32) -> Self {
        BspNode {
            n: [0.0; 3],
            d: 0.0,
            link: first,
            count,
        }
    }

    fn interior(n: Vec3, d: f32, front: u32) -> Self {
        BspNode {
            n: n.to_array(),
            d,
            link: front,
            count: INTERIOR,
        }
    }

    #[inline]
    fn is_leaf(self) -> bool {
        self.count != INTERIOR
    }
}

/// A BSP tree over primitives known by their bounds and, for triangles, their vertices.
#[derive(Clone, Debug)]
pub struct Bsp {
    nodes: Vec<BspNode>,
    prims: Vec<u32>,
    bounds: Aabb,
}

impl Default for Bsp {
    fn default() -> Self {
        Bsp::build(&[], None, BspSplit::default())
    }
}

impl Bsp {
    /// Builds over the primitives with valid bounds ([`super::valid_bounds`]); others are
    /// left out. `triangles`, when given, holds each primitive's vertices (primitive `i` must
    /// lie within `bounds[i]`): their planes are the candidates, and a triangle is filed by
    /// its vertices rather than its box. Without it, primitives are boxes, and the candidate
    /// planes pass through their centres.
    ///
    /// # Panics
    /// If `triangles` and `bounds` differ in length.
    pub fn build(bounds: &[Aabb], triangles: Option<&[[Vec3; 3]]>, split: BspSplit) -> Self {
        Bsp::build_seeded(bounds, triangles, split, DEFAULT_SEED)
    }

    /// [`Bsp::build`] with the seed of the random choices.
    pub fn build_seeded(
        bounds: &[Aabb],
        triangles: Option<&[[Vec3; 3]]>,
        split: BspSplit,
        seed: u64,
    ) -> Self {
        if let Some(t) = triangles {
            assert_eq!(t.len(), bounds.len(), "one triangle per bounding box");
        }
        let (nodes, prims, all) = build::build(bounds, triangles, split, seed);
        Bsp {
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
        self.nodes.capacity() * std::mem::size_of::<BspNode>() + self.prims.capacity() * 4
    }
}

impl super::LeafWalk for Bsp {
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
mod tests;
