//! The closed set of acceleration structures, chosen per scene (`accel` command) or per run
//! (`--accel`).

use super::{BruteForce, KdTree, Octree, UniformGrid, WideBvh};
use crate::math::{Aabb, Ray};

/// Which structure to build.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AccelKind {
    /// 8-wide BVH (the fast default).
    #[default]
    Bvh,
    /// 8-wide BVH over pre-split triangles: slower to build, faster to trace on meshes with
    /// long or diagonal triangles. Same as `Bvh` for analytic shapes.
    BvhHigh,
    /// SAH kd-tree with mailboxing.
    KdTree,
    /// Uniform grid, 3D-DDA, mailboxing.
    Grid,
    /// Adaptive octree.
    Octree,
    /// Test everything.
    BruteForce,
}

impl AccelKind {
    /// All kinds, in report order.
    pub const ALL: [AccelKind; 6] = [
        AccelKind::Bvh,
        AccelKind::BvhHigh,
        AccelKind::KdTree,
        AccelKind::Grid,
        AccelKind::Octree,
        AccelKind::BruteForce,
    ];

    /// The name used on the command line and in scene files.
    pub fn name(self) -> &'static str {
        match self {
            AccelKind::Bvh => "bvh",
            AccelKind::BvhHigh => "bvh-hq",
            AccelKind::KdTree => "kdtree",
            AccelKind::Grid => "grid",
            AccelKind::Octree => "octree",
            AccelKind::BruteForce => "none",
        }
    }

    /// Parses a name (`none` and `brute` both mean brute force).
    pub fn parse(s: &str) -> Option<AccelKind> {
        match s {
            "brute" => Some(AccelKind::BruteForce),
            _ => Self::ALL.into_iter().find(|k| k.name() == s),
        }
    }
}

/// A structure of any kind over primitives known by their bounds.
#[derive(Clone, Debug)]
pub enum Accelerator {
    /// See [`WideBvh`].
    Bvh(WideBvh),
    /// See [`KdTree`].
    KdTree(KdTree),
    /// See [`UniformGrid`].
    Grid(UniformGrid),
    /// See [`Octree`].
    Octree(Octree),
    /// See [`BruteForce`].
    BruteForce(BruteForce),
}

impl Accelerator {
    /// Builds a structure of `kind`.
    pub fn build(kind: AccelKind, bounds: &[Aabb]) -> Accelerator {
        match kind {
            AccelKind::Bvh | AccelKind::BvhHigh => Accelerator::Bvh(WideBvh::build(bounds)),
            AccelKind::KdTree => Accelerator::KdTree(KdTree::build(bounds)),
            AccelKind::Grid => Accelerator::Grid(UniformGrid::build(bounds)),
            AccelKind::Octree => Accelerator::Octree(Octree::build(bounds)),
            AccelKind::BruteForce => Accelerator::BruteForce(BruteForce::build(bounds)),
        }
    }

    /// Bounds of all primitives.
    pub fn bounds(&self) -> Aabb {
        match self {
            Accelerator::Bvh(a) => a.bounds(),
            Accelerator::KdTree(a) => a.bounds(),
            Accelerator::Grid(a) => a.bounds(),
            Accelerator::Octree(a) => a.bounds(),
            Accelerator::BruteForce(a) => a.bounds(),
        }
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        match self {
            Accelerator::Bvh(a) => a.memory_bytes(),
            Accelerator::KdTree(a) => a.memory_bytes(),
            Accelerator::Grid(a) => a.memory_bytes(),
            Accelerator::Octree(a) => a.memory_bytes(),
            Accelerator::BruteForce(a) => a.memory_bytes(),
        }
    }

    /// Nearest hit; `test(prim, t_max)` intersects one primitive.
    #[inline]
    pub fn closest<H: Copy>(
        &self,
        ray: &Ray,
        test: impl FnMut(u32, f32) -> Option<(f32, H)>,
    ) -> Option<(u32, f32, H)> {
        match self {
            Accelerator::Bvh(a) => a.closest(ray, test),
            Accelerator::KdTree(a) => a.closest(ray, test),
            Accelerator::Grid(a) => a.closest(ray, test),
            Accelerator::Octree(a) => a.closest(ray, test),
            Accelerator::BruteForce(a) => a.closest(ray, test),
        }
    }

    /// True when `test(prim, t_max)` reports any hit.
    #[inline]
    pub fn any(&self, ray: &Ray, test: impl FnMut(u32, f32) -> bool) -> bool {
        match self {
            Accelerator::Bvh(a) => a.any(ray, test),
            Accelerator::KdTree(a) => a.any(ray, test),
            Accelerator::Grid(a) => a.any(ray, test),
            Accelerator::Octree(a) => a.any(ray, test),
            Accelerator::BruteForce(a) => a.any(ray, test),
        }
    }
}
