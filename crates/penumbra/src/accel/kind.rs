//! The closed set of acceleration structures, chosen per scene (`accel` command) or per run
//! (`--accel`).

use super::{BruteForce, Bsp, BspSplit, KdTree, Octree, UniformGrid, WideBvh};
use crate::math::{Aabb, Ray, Vec3};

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
    /// BSP tree with arbitrary splitting planes, chosen by the strategy; mailboxing.
    Bsp(BspSplit),
    /// Uniform grid, 3D-DDA, mailboxing.
    Grid,
    /// Adaptive octree.
    Octree,
    /// Test everything.
    BruteForce,
}

impl AccelKind {
    /// All kinds, in report order.
    pub const ALL: [AccelKind; 8] = [
        AccelKind::Bvh,
        AccelKind::BvhHigh,
        AccelKind::KdTree,
        AccelKind::Bsp(BspSplit::Best),
        AccelKind::Bsp(BspSplit::RandomPolygon),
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
            AccelKind::Bsp(BspSplit::Best) => "bsp",
            AccelKind::Bsp(BspSplit::RandomPolygon) => "bsp-random",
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
    /// See [`Bsp`].
    Bsp(Bsp),
    /// See [`UniformGrid`].
    Grid(UniformGrid),
    /// See [`Octree`].
    Octree(Octree),
    /// See [`BruteForce`].
    BruteForce(BruteForce),
}

impl Accelerator {
    /// Builds a structure of `kind` over primitives known only by their bounds.
    pub fn build(kind: AccelKind, bounds: &[Aabb]) -> Accelerator {
        Accelerator::build_over(kind, bounds, None)
    }

    /// Builds a structure of `kind` over triangles with the given bounds (`bounds[i]` holds
    /// `triangles[i]`): the BSP takes its planes from them, the others use the bounds alone.
    pub fn build_triangles(
        kind: AccelKind,
        bounds: &[Aabb],
        triangles: &[[Vec3; 3]],
    ) -> Accelerator {
        Accelerator::build_over(kind, bounds, Some(triangles))
    }

    /// The one dispatch behind both builders.
    fn build_over(kind: AccelKind, bounds: &[Aabb], triangles: Option<&[[Vec3; 3]]>) -> Self {
        match kind {
            AccelKind::Bvh | AccelKind::BvhHigh => Accelerator::Bvh(WideBvh::build(bounds)),
            AccelKind::KdTree => Accelerator::KdTree(KdTree::build(bounds)),
            AccelKind::Bsp(split) => Accelerator::Bsp(Bsp::build(bounds, triangles, split)),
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
            Accelerator::Bsp(a) => a.bounds(),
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
            Accelerator::Bsp(a) => a.memory_bytes(),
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
            Accelerator::Bsp(a) => a.closest(ray, test),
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
            Accelerator::Bsp(a) => a.any(ray, test),
            Accelerator::Grid(a) => a.any(ray, test),
            Accelerator::Octree(a) => a.any(ray, test),
            Accelerator::BruteForce(a) => a.any(ray, test),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_parses_back_from_its_unique_name() {
        for (i, k) in AccelKind::ALL.into_iter().enumerate() {
            assert_eq!(AccelKind::parse(k.name()), Some(k), "{k:?}");
            assert!(AccelKind::ALL[..i].iter().all(|o| o.name() != k.name()));
        }
        assert_eq!(
            AccelKind::parse("bsp"),
            Some(AccelKind::Bsp(BspSplit::Best))
        );
        assert_eq!(
            AccelKind::parse("bsp-random"),
            Some(AccelKind::Bsp(BspSplit::RandomPolygon))
        );
        assert_eq!(AccelKind::parse("bsp-best"), None);
    }
}
