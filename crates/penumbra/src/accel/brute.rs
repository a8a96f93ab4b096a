//! No acceleration: every primitive is tested. The reference the other structures are checked
//! against, and the baseline of `penumbra bench`.

use crate::math::{Aabb, Ray};

/// Tests every primitive whose bounds are valid.
#[derive(Clone, Debug, Default)]
pub struct BruteForce {
    prims: Vec<u32>,
    bounds: Aabb,
}

impl BruteForce {
    /// Keeps the primitives with non-empty, finite bounds.
    pub fn build(bounds: &[Aabb]) -> Self {
        let prims: Vec<u32> = (0..bounds.len() as u32)
            .filter(|&i| super::valid_bounds(&bounds[i as usize]))
            .collect();
        let all = prims
            .iter()
            .fold(Aabb::EMPTY, |a, &i| a.union(&bounds[i as usize]));
        BruteForce { prims, bounds: all }
    }

    /// Bounds of all primitives.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Nearest hit: `test(prim, t_max)` returns a hit parameter (below `t_max`) and payload.
    pub fn closest<H: Copy>(
        &self,
        ray: &Ray,
        test: impl FnMut(u32, f32) -> Option<(f32, H)>,
    ) -> Option<(u32, f32, H)> {
        super::closest_by(self, ray, test)
    }

    /// True when `test` reports a hit for any primitive.
    pub fn any(&self, ray: &Ray, test: impl FnMut(u32, f32) -> bool) -> bool {
        super::any_by(self, ray, test)
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.prims.capacity() * 4
    }
}

impl super::LeafWalk for BruteForce {
    /// Every primitive, in index order.
    #[inline(always)]
    fn walk_leaves(
        &self,
        _ray: &Ray,
        limit: &mut f32,
        mut leaf_prim: impl FnMut(u32, &mut f32) -> bool,
    ) -> bool {
        self.prims.iter().any(|&p| leaf_prim(p, limit))
    }
}
