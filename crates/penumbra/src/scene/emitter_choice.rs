//! How the scene chooses the emitter that lights a point: by power, or through the light
//! BVH where `lightselection` asks for it, and which emitter a primitive is.

use super::{emitters, LightSelection, Scene};
use crate::math::Vec3;

impl Scene {
    /// An emitter chosen by `u` in [0, 1) to light the point `p` with shading normal `n`,
    /// as the scene's `lightselection` says, and the probability of that choice; `None`
    /// without emitters.
    #[inline]
    pub fn pick_emitter(&self, u: f32, p: Vec3, n: Vec3) -> Option<(usize, f32)> {
        match &self.light_bvh {
            None => self.pick_emitter_by_power(u),
            Some(bvh) => bvh.pick(u, p, n),
        }
    }

    /// Probability that [`Scene::pick_emitter`] chooses emitter `i` for the point `p` with
    /// shading normal `n`.
    #[inline]
    pub fn emitter_probability(&self, i: usize, p: Vec3, n: Vec3) -> f32 {
        match &self.light_bvh {
            None => self.emitter_probability_by_power(i),
            Some(bvh) => bvh.probability(i, p, n),
        }
    }

    /// How the scene chooses lights.
    #[inline]
    pub fn light_selection(&self) -> LightSelection {
        self.settings.light_selection
    }

    /// An emitter chosen in proportion to its power by `u` in [0, 1), and the probability of
    /// that choice; `None` without emitters. The choice of `lightselection power`, and of
    /// the path tracer's lanes, which take no vertex under another selection
    /// ([`crate::fast_paths::lane_vertices`]).
    #[inline]
    pub fn pick_emitter_by_power(&self, u: f32) -> Option<(usize, f32)> {
        if self.emitters.is_empty() {
            return None;
        }
        let i = self
            .emitter_cdf
            .partition_point(|&c| c <= u)
            .min(self.emitters.len() - 1);
        Some((i, self.emitter_probability_by_power(i)))
    }

    /// Whether every emitter is planar (a parallelogram or a triangle) and of constant
    /// radiance, as the path tracer's lanes sample them.
    #[inline]
    pub fn emitters_planar(&self) -> bool {
        self.emitters_planar
    }

    /// The emitters' sampling data, one array per quantity, for code that samples many
    /// at once.
    #[inline]
    pub fn planar_emitters(&self) -> &crate::light::planar::PlanarEmitters {
        &self.planar_emitters
    }

    /// The cumulative distribution by which [`Scene::pick_emitter_by_power`] chooses
    /// emitters (one entry per emitter, ending at 1), for back ends that sample lights on
    /// their own (the GPU).
    pub fn emitter_cdf(&self) -> &[f32] {
        &self.emitter_cdf
    }

    /// Probability that [`Scene::pick_emitter_by_power`] chooses emitter `i`.
    #[inline]
    pub fn emitter_probability_by_power(&self, i: usize) -> f32 {
        emitters::choice_probability(&self.emitter_cdf, i)
    }

    /// The emitter that primitive `prim` of `object` is, if it is one.
    #[inline]
    pub fn emitter_at(&self, object: u32, prim: u32) -> Option<u32> {
        match self.object_emitters[object as usize].get(prim as usize) {
            Some(&e) if e != u32::MAX => Some(e),
            _ => None,
        }
    }
}
