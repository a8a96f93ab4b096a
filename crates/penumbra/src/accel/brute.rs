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
        mut test: impl FnMut(u32, f32) -> Option<(f32, H)>,
    ) -> Option<(u32, f32, H)> {
        let mut best = None;
        let mut t_max = ray.t_max;
        for &p in &self.prims {
            if let Some((t, h)) = test(p, t_max) {
                if t < t_max {
                    t_max = t;
                    best = Some((p, t, h));
                }
            }
        }
        best
    }

    /// True when `test` reports a hit for any primitive.
    pub fn any(&self, ray: &Ray, mut test: impl FnMut(u32, f32) -> bool) -> bool {
        self.prims.iter().any(|&p| test(p, ray.t_max))
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.prims.capacity() * 4
    }
}
