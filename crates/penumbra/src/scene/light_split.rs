//! How next event estimation divides its light samples among the three kinds of light: the
//! environment, the area emitters and the punctual lights (point, spot, directional), and
//! the choice that one uniform number makes among them.

use super::punctual::PunctualLights;
use crate::light::{Emitter, EnvironmentLight};
use crate::math::Aabb;

/// The radius of the sphere around `bounds` (0 for empty bounds): the scene's size for the
/// powers of lights at infinity.
pub(super) fn bounding_radius(bounds: Aabb) -> f32 {
    if bounds.is_empty() {
        0.0
    } else {
        0.5 * bounds.diagonal().length()
    }
}

/// The probabilities with which next event estimation samples the environment, a punctual
/// light or an emitter ([`LightSplit::new`]). Kept as two cut points of [0, 1): below
/// `environment` the environment, below `not_emitters` a punctual light, above an emitter; so
/// that without punctual lights both cut points are the environment's probability and every
/// number and product is the one the two-way choice gave.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightSplit {
    environment: f32,
    not_emitters: f32,
}

/// What a number `u` in [0, 1) chooses ([`LightSplit::choose`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightChoice {
    /// The environment.
    Environment,
    /// A punctual light, chosen by this number (`u` stretched over their share).
    Punctual(f32),
    /// An emitter, chosen by this number (`u` stretched over the emitters' share).
    Emitter(f32),
}

/// The part of the numbers divided evenly among the kinds of light present; the rest goes by
/// their shares of the power. With the environment and emitters alone this keeps a quarter
/// for each ([`LightSplit::new`] says why).
pub const EVEN_PART: f64 = 0.5;

/// The largest f32 below 1: where a number in [0, 1) is stretched, it stays below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

impl LightSplit {
    /// The split for an environment of power `environment` (`None`: none), emitters of total
    /// power `emitters` and punctual lights of total power `punctual`, all in the measure of
    /// [`crate::light::emitter_power`]. Each kind present (the environment if there is one,
    /// the others where their power is positive) gets `EVEN_PART / n` of the numbers, n the
    /// number of kinds present, plus `1 - EVEN_PART` times its share of the power; a kind
    /// present alone gets them all, and so does an environment of no finite power. Without
    /// any light, every number goes to the emitters (of which there may be some of no
    /// power, then chosen evenly).
    ///
    /// The power share alone measures the environment (as pbrt-v4) and directional lights
    /// over the scene's whole cross-section: a sky beside a small area light over a wide
    /// floor took 98 % of the samples, starving the light (the suite's `spot`: relative MSE
    /// 0.0137 against 0.0078 with the floor's mixture, at equal samples). Keeping a quarter
    /// for each of two kinds costs at most a third more samples where one of them is all
    /// that matters (with three kinds, a sixth each: at most half more).
    pub fn new(environment: Option<f64>, emitters: f64, punctual: f64) -> Self {
        if environment.is_some_and(|p| !p.is_finite()) {
            return LightSplit::only_environment();
        }
        let env_power = environment.unwrap_or(0.0);
        let present = [environment.is_some(), punctual > 0.0, emitters > 0.0];
        let kinds = present.iter().filter(|&&p| p).count();
        if kinds <= 1 {
            return match present {
                [true, _, _] => LightSplit::only_environment(),
                [_, true, _] => LightSplit {
                    environment: 0.0,
                    not_emitters: 1.0,
                },
                _ => LightSplit::default(),
            };
        }
        let total = env_power + emitters + punctual;
        let floor = EVEN_PART / kinds as f64;
        let rest = 1.0 - kinds as f64 * floor;
        let share = |present: bool, power: f64| match present {
            true => floor + rest * (power / total),
            false => 0.0,
        };
        let p_env = share(present[0], env_power);
        let p_punctual = share(present[1], punctual);
        LightSplit {
            environment: p_env as f32,
            not_emitters: match present[2] {
                true => (p_env + p_punctual) as f32,
                // No numbers left to the emitters, not even by rounding.
                false => 1.0,
            },
        }
    }

    /// The split of a scene with environment `env`, `emitters` and `punctual` lights, inside
    /// `bounds`: the environment's power for the radius of the sphere around `bounds`
    /// ([`EnvironmentLight::power`], as pbrt-v4), the emitters' by
    /// [`crate::light::emitter_power`], as [`LightSplit::new`] weighs them.
    pub(super) fn of_scene(
        env: Option<&EnvironmentLight>,
        emitters: &[Emitter],
        punctual: &PunctualLights,
        bounds: Aabb,
    ) -> Self {
        let env_power = env.map(|e| e.power(bounding_radius(bounds)) as f64);
        let emitter_power: f64 = emitters.iter().map(crate::light::emitter_power).sum();
        LightSplit::new(env_power, emitter_power, punctual.power())
    }

    /// Every number to the environment.
    fn only_environment() -> Self {
        LightSplit {
            environment: 1.0,
            not_emitters: 1.0,
        }
    }

    /// The probability of sampling the environment.
    #[inline]
    pub fn environment(&self) -> f32 {
        self.environment
    }

    /// The probability of sampling a punctual light (any one).
    #[inline]
    pub fn punctual(&self) -> f32 {
        self.not_emitters - self.environment
    }

    /// The probability of sampling an emitter (any one).
    #[inline]
    pub fn emitters(&self) -> f32 {
        1.0 - self.not_emitters
    }

    /// The kind of light that `u` in [0, 1) chooses, and the number that chooses within the
    /// kind (`u` stretched over the kind's share). Without an environment and punctual
    /// lights every `u` goes to the emitters unchanged.
    #[inline]
    pub fn choose(&self, u: f32) -> LightChoice {
        let (env, before) = (self.environment, self.not_emitters);
        if !(before > 0.0) {
            LightChoice::Emitter(u)
        } else if u < env {
            LightChoice::Environment
        } else if u < before {
            LightChoice::Punctual(((u - env) / (before - env)).min(ONE_MINUS_EPSILON))
        } else {
            LightChoice::Emitter(((u - before) / (1.0 - before)).min(ONE_MINUS_EPSILON))
        }
    }
}

impl super::Scene {
    /// How next event estimation divides its samples among the environment, the punctual
    /// lights and the emitters.
    #[inline]
    pub fn light_split(&self) -> LightSplit {
        self.light_split
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_kinds_keep_a_quarter_each_and_the_rest_by_power() {
        // The two-way rule of the environment and the emitters, bit for bit.
        for (env, emitters) in [(1.0f64, 3.0f64), (5.0, 0.25), (0.0, 2.0)] {
            let s = LightSplit::new(Some(env), emitters, 0.0);
            let share = env / (env + emitters);
            assert_eq!(s.environment(), (0.25 + 0.5 * share) as f32);
            assert_eq!(s.punctual(), 0.0);
            assert_eq!(s.emitters(), 1.0 - s.environment());
        }
        let s = LightSplit::new(None, 3.0, 1.0);
        assert_eq!(s.environment(), 0.0);
        assert!((s.punctual() - (0.25 + 0.5 * 0.25)).abs() < 1e-7);
        assert!((s.emitters() - (0.25 + 0.5 * 0.75)).abs() < 1e-7);
    }

    #[test]
    fn three_kinds_keep_a_sixth_each_and_sum_to_one() {
        let (env, emitters, punctual) = (2.0, 5.0, 1.0);
        let s = LightSplit::new(Some(env), emitters, punctual);
        let want = |p: f64| (1.0 / 6.0 + 0.5 * p / 8.0) as f32;
        assert!((s.environment() - want(env)).abs() < 1e-7);
        assert!((s.punctual() - want(punctual)).abs() < 1e-7);
        assert!((s.emitters() - want(emitters)).abs() < 1e-7);
        assert!((s.environment() + s.punctual() + s.emitters() - 1.0).abs() < 1e-7);
    }

    #[test]
    fn a_kind_alone_takes_every_number() {
        assert_eq!(LightSplit::new(None, 0.0, 0.0), LightSplit::default());
        assert_eq!(LightSplit::new(None, 2.0, 0.0).emitters(), 1.0);
        assert_eq!(LightSplit::new(Some(1.0), 0.0, 0.0).environment(), 1.0);
        assert_eq!(
            LightSplit::new(Some(f64::INFINITY), 1.0, 1.0).environment(),
            1.0
        );
        let punctual = LightSplit::new(None, 0.0, 3.0);
        assert_eq!((punctual.punctual(), punctual.emitters()), (1.0, 0.0));
        // Without emitters nothing is left to them, whatever the rounding.
        let s = LightSplit::new(Some(0.3), 0.0, 0.7);
        assert_eq!(s.emitters(), 0.0);
        let last = s.choose(ONE_MINUS_EPSILON);
        assert!(
            matches!(last, LightChoice::Punctual(u) if u > 0.9999 && u < 1.0),
            "{last:?}"
        );
    }

    #[test]
    fn numbers_choose_by_the_cut_points_and_are_stretched_over_their_kind() {
        let s = LightSplit {
            environment: 0.25,
            not_emitters: 0.75,
        };
        assert_eq!(s.choose(0.1), LightChoice::Environment);
        assert_eq!(s.choose(0.25), LightChoice::Punctual(0.0));
        assert_eq!(s.choose(0.5), LightChoice::Punctual(0.5));
        assert_eq!(s.choose(0.75), LightChoice::Emitter(0.0));
        assert_eq!(s.choose(0.875), LightChoice::Emitter(0.5));
        // Without other kinds the emitters take `u` unchanged.
        assert_eq!(LightSplit::default().choose(0.3), LightChoice::Emitter(0.3));
    }
}
