//! The scene's punctual lights (point, spot, directional: [`Light::is_punctual`]): which of
//! its lights they are, and the choice of one in proportion to its power, which next event
//! estimation makes once it has chosen a punctual light at all ([`super::LightSplit`]).

use super::light_split::bounding_radius;
use crate::light::Light;
use crate::math::Aabb;

/// The punctual lights of a scene's `lights`, by index, with the cumulative distribution of
/// their powers ([`Light::punctual_power`]).
#[derive(Clone, Debug, Default)]
pub(super) struct PunctualLights {
    indices: Vec<u32>,
    cdf: Vec<f32>,
    /// Their total power.
    power: f64,
}

impl PunctualLights {
    /// The punctual lights among `lights`, in a scene bounded by `bounds` (which sizes a
    /// directional light's power).
    pub(super) fn new(lights: &[Light], bounds: Aabb) -> Self {
        let radius = bounding_radius(bounds);
        let (indices, power): (Vec<u32>, Vec<f64>) = (0..lights.len() as u32)
            .filter(|&i| lights[i as usize].is_punctual())
            .map(|i| (i, lights[i as usize].punctual_power(radius)))
            .unzip();
        PunctualLights {
            cdf: super::emitters::cdf_of_powers(&power),
            power: power.iter().sum(),
            indices,
        }
    }

    /// Their total power, in the measure of [`crate::light::emitter_power`].
    pub(super) fn power(&self) -> f64 {
        self.power
    }
}

impl super::Scene {
    /// Whether the scene has punctual lights.
    #[inline]
    pub fn has_punctual_lights(&self) -> bool {
        !self.punctual.indices.is_empty()
    }

    /// The punctual lights, in the order of [`super::Scene::lights`].
    pub fn punctual_lights(&self) -> impl Iterator<Item = &Light> + '_ {
        self.punctual
            .indices
            .iter()
            .map(|&i| &self.lights[i as usize])
    }

    /// The cumulative distribution by power that [`Self::pick_punctual`] chooses from, in the
    /// order of [`Self::punctual_lights`] (the GPU backend's copy of the choice).
    pub fn punctual_cdf(&self) -> &[f32] {
        &self.punctual.cdf
    }

    /// A punctual light chosen in proportion to its power by `u` in [0, 1), and the
    /// probability of that choice among the punctual lights; `None` without any.
    #[inline]
    pub fn pick_punctual(&self, u: f32) -> Option<(&Light, f32)> {
        let PunctualLights { indices, cdf, .. } = &self.punctual;
        if indices.is_empty() {
            return None;
        }
        let k = cdf.partition_point(|&c| c <= u).min(indices.len() - 1);
        let p = super::emitters::choice_probability(cdf, k);
        Some((&self.lights[indices[k] as usize], p))
    }
}

#[cfg(test)]
mod tests {
    use crate::format::test_scene::{load_str, ParseOptions};
    use crate::light::Light;

    #[test]
    fn punctual_lights_are_chosen_in_proportion_to_their_power() {
        // A point light of intensity 1 (power 4), a spot of 1 with a full hemisphere cone
        // (power 2), and a directional light of 0.5 over a scene of radius sqrt(3) (power
        // 1.5); the quad light is an emitter, not among them.
        let text = "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 45\n\
                    point 0 0 3 1 1 1\nspot 0 0 3 0 0 -1 1 1 1 90 90\n\
                    quadLight -1 -1 -1 2 0 0 0 2 0 1 1 1\ndirectional 0 0 1 0.5 0.5 0.5\n\
                    vertex -1 -1 1\nvertex 1 1 1\nvertex 1 -1 1\ntri 0 2 1\n";
        let scene = load_str("p.test", text, ParseOptions::default())
            .unwrap()
            .scene;
        let kinds: Vec<&str> = scene.punctual_lights().map(Light::kind_name).collect();
        assert_eq!(kinds, ["point", "spot", "directional"]);
        let want = [4.0 / 7.5, 2.0 / 7.5, 1.5 / 7.5];
        let n = 30_000;
        let mut counts = [0usize; 3];
        for k in 0..n {
            let (light, p) = scene.pick_punctual((k as f32 + 0.5) / n as f32).unwrap();
            let i = kinds.iter().position(|&k| k == light.kind_name()).unwrap();
            assert!((p as f64 - want[i]).abs() < 1e-5, "{i}: {p}");
            counts[i] += 1;
        }
        for i in 0..3 {
            let share = counts[i] as f64 / n as f64;
            assert!((share - want[i]).abs() < 1e-3, "{i}: {share}");
        }
    }
}
