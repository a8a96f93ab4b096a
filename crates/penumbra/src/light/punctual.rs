//! Punctual lights (point, spot, directional): what each sends to a point, its power for light
//! selection, and the checks of a spot's cone. They have no area, so no ray can hit one: only
//! light sampling finds them (delta lights, [`crate::integrator`]'s light samples say so).

use super::bounds::luminance;
use super::Light;
use crate::math::{offset_ray_origin, Ray, Vec3};

/// Light arriving at a point from a punctual light ([`Light::incident`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incident {
    /// Unit direction toward the light.
    pub wi: Vec3,
    /// The irradiance it brings to a surface facing it (times the cosine on any other): the
    /// light's colour times its falloff at this distance and angle.
    pub light: Vec3,
    /// Where the light is; `None` for a light at infinity.
    pub position: Option<Vec3>,
}

impl Incident {
    /// The shadow ray from `p` (geometric normal `ng`) toward the light: to infinity for a
    /// light at infinity, else the segment to the light's position up to `t_max` of it (short
    /// of the light: a light on a surface is not blocked by that surface).
    #[inline]
    pub fn shadow_ray(&self, p: Vec3, ng: Vec3, t_max: f32) -> Ray {
        let origin = offset_ray_origin(p, ng, self.wi);
        match self.position {
            Some(q) => Ray::segment(origin, q - origin, t_max),
            None => Ray::new(origin, self.wi),
        }
    }
}

/// Why a spot light's cone is unusable.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SpotError {
    /// A direction that is zero or not finite.
    #[error("spot light direction must be a non-zero finite vector")]
    Direction,
    /// Cone angles outside 0 <= inner <= outer <= 90 degrees.
    #[error(
        "spot light cone angles must satisfy 0 <= inner <= outer <= 90 degrees, got inner \
         {inner} and outer {outer}"
    )]
    Angles {
        /// Inner angle, degrees.
        inner: f32,
        /// Outer angle, degrees.
        outer: f32,
    },
    /// Cone cosines outside 0 <= cos_outer <= cos_inner <= 1.
    #[error(
        "spot light cone cosines must satisfy 0 <= cos_outer <= cos_inner <= 1 (angles 0 <= \
         inner <= outer <= 90 degrees), got cos_inner {cos_inner} and cos_outer {cos_outer}"
    )]
    Cosines {
        /// Cosine of the inner angle.
        cos_inner: f32,
        /// Cosine of the outer angle.
        cos_outer: f32,
    },
}

/// How far below 0 the cosine of an outer angle may lie and still count as 90 degrees: cos of
/// the f32 nearest pi/2 is -4.4e-8.
const COS_SLACK: f32 = 1e-6;

/// How a spot fades between its inner and outer cones, at angle theta from its axis, with
/// t = clamp((cos theta - cos_outer) / (cos_inner - cos_outer), 0, 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SpotFalloff {
    /// KHR_lights_punctual's t^2 (glTF, the `.test` format, Python).
    #[default]
    Gltf,
    /// pbrt-v4's smoothstep 3 t^2 - 2 t^3 (its `SpotLight::I`), for pbrt scenes.
    Smoothstep,
}

impl SpotFalloff {
    /// The falloff at `cos_theta` for cones of cosines `cos_inner` and `cos_outer`. Where
    /// the cones coincide there is no band to blend over: a hard edge, 1 inside the cone
    /// (its edge included) and 0 outside.
    #[inline]
    pub fn at(self, cos_theta: f32, cos_inner: f32, cos_outer: f32) -> f32 {
        if !(cos_inner > cos_outer) {
            return if cos_theta >= cos_outer { 1.0 } else { 0.0 };
        }
        let t = ((cos_theta - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
        match self {
            SpotFalloff::Gltf => t * t,
            SpotFalloff::Smoothstep => t * t * (3.0 - 2.0 * t),
        }
    }
}

impl Light {
    /// A spot light at `position` shining along `direction` (any length but zero), of
    /// radiant intensity `color` inside the inner cone, fading to nothing at the outer cone
    /// as glTF's spots do ([`SpotFalloff::Gltf`], [`Light::with_spot_falloff`] for others);
    /// the cones' half-angles in degrees, `0 <= inner <= outer <= 90`. The direction is
    /// checked (and made unit) where the light is added ([`Light::checked`]).
    pub fn spot_degrees(
        position: Vec3,
        direction: Vec3,
        color: Vec3,
        inner: f32,
        outer: f32,
    ) -> Result<Light, SpotError> {
        // Also false for NaN.
        if !(0.0 <= inner && inner <= outer && outer <= 90.0) {
            return Err(SpotError::Angles { inner, outer });
        }
        // Clamped: cos(90 degrees) in f32 is a little below 0.
        let cos = |deg: f32| deg.to_radians().cos().clamp(0.0, 1.0);
        Ok(Light::Spot {
            position,
            direction,
            color,
            cos_inner: cos(inner),
            cos_outer: cos(outer),
            falloff: SpotFalloff::Gltf,
        })
    }

    /// This light with a spot's falloff set to `falloff` (other lights as they are).
    pub fn with_spot_falloff(mut self, falloff: SpotFalloff) -> Light {
        if let Light::Spot { falloff: f, .. } = &mut self {
            *f = falloff;
        }
        self
    }

    /// The light as a scene keeps it: a spot's direction made unit and its cosines checked
    /// (0 <= cos_outer <= cos_inner <= 1, an outer cosine a rounding error below 0 taken as
    /// 0); any other light as it is.
    pub fn checked(self) -> Result<Light, SpotError> {
        let Light::Spot {
            position,
            direction,
            color,
            cos_inner,
            cos_outer,
            falloff,
        } = self
        else {
            return Ok(self);
        };
        let direction = Some(direction)
            .filter(|d| d.is_finite())
            .and_then(Vec3::try_normalize)
            .ok_or(SpotError::Direction)?;
        if !(-COS_SLACK <= cos_outer && cos_outer <= cos_inner && cos_inner <= 1.0) {
            return Err(SpotError::Cosines {
                cos_inner,
                cos_outer,
            });
        }
        Ok(Light::Spot {
            position,
            direction,
            color,
            cos_inner: cos_inner.max(0.0),
            cos_outer: cos_outer.max(0.0),
            falloff,
        })
    }

    /// Whether this is a punctual light (point, spot or directional), which only light
    /// sampling finds; the others are area lights, sampled as [`super::Emitter`]s.
    #[inline]
    pub fn is_punctual(&self) -> bool {
        !matches!(self, Light::Quad { .. })
    }

    /// The light that this punctual light sends to the point `p`; `None` where it sends none
    /// (outside a spot's cone, at the light's own position) or is an area light.
    ///
    /// A point light falls off by its OpenGL attenuation ([`Light::attenuation_at`]), the
    /// course's; a spot by the inverse square of the distance (glTF's and pbrt-v4's) and by
    /// its [`SpotFalloff`]; a directional light not at all.
    #[inline]
    pub fn incident(&self, p: Vec3) -> Option<Incident> {
        match *self {
            Light::Point {
                position,
                color,
                attenuation,
            } => {
                let to = position - p;
                let d = to.length();
                (d > 0.0).then(|| Incident {
                    wi: to / d,
                    light: color * Light::attenuation_at(attenuation, d),
                    position: Some(position),
                })
            }
            Light::Spot {
                position,
                direction,
                color,
                cos_inner,
                cos_outer,
                falloff,
            } => {
                let to = position - p;
                let d = to.length();
                if !(d > 0.0) {
                    return None;
                }
                let wi = to / d;
                let falloff = falloff.at(-wi.dot(direction), cos_inner, cos_outer);
                (falloff > 0.0).then(|| Incident {
                    wi,
                    light: color * (falloff / (d * d)),
                    position: Some(position),
                })
            }
            Light::Directional { direction, color } => Some(Incident {
                wi: direction,
                light: color,
                position: None,
            }),
            Light::Quad { .. } => None,
        }
    }

    /// The power that light selection weighs this punctual light by, for a scene within a
    /// sphere of radius `scene_radius`, in the measure of [`super::emitter_power`] (pbrt-v4's
    /// `Phi` over pi, in luminance): a point light's 4 pi I, a spot's 2 pi I (1 - (cos_inner +
    /// cos_outer) / 2) (exact for the smoothstep falloff, a fair weight for glTF's) and a
    /// directional light's E pi r^2 (the flux through a disk of the scene's radius), each
    /// over pi. A point light's attenuation is left out: the course's
    /// default (none) has no finite power, and the choice needs only a fair weight. 0 for
    /// area lights.
    pub fn punctual_power(&self, scene_radius: f32) -> f64 {
        match *self {
            Light::Point { color, .. } => 4.0 * luminance(color),
            Light::Spot {
                color,
                cos_inner,
                cos_outer,
                ..
            } => {
                let band = 1.0 - 0.5 * (cos_inner as f64 + cos_outer as f64);
                2.0 * luminance(color) * band
            }
            Light::Directional { color, .. } => {
                luminance(color) * scene_radius as f64 * scene_radius as f64
            }
            Light::Quad { .. } => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spot_falls_off_as_the_square_of_its_band_position() {
        let spot_falloff = |c, i, o| SpotFalloff::Gltf.at(c, i, o);
        let (inner, outer) = (20f32.to_radians().cos(), 40f32.to_radians().cos());
        // Inside the inner cone, on its edge, in the band, on the outer edge, outside.
        assert_eq!(spot_falloff(1.0, inner, outer), 1.0);
        assert_eq!(spot_falloff(inner, inner, outer), 1.0);
        let c = 30f32.to_radians().cos();
        let t = (c - outer) / (inner - outer);
        assert_eq!(spot_falloff(c, inner, outer), t * t);
        assert!(t > 0.3 && t < 0.7, "{t}");
        assert_eq!(spot_falloff(outer, inner, outer), 0.0);
        assert_eq!(spot_falloff(50f32.to_radians().cos(), inner, outer), 0.0);
        assert_eq!(spot_falloff(-1.0, inner, outer), 0.0);
        // Equal cones: a hard edge, the edge itself inside.
        assert_eq!(spot_falloff(c, outer, outer), 1.0);
        assert_eq!(spot_falloff(outer, outer, outer), 1.0);
        assert_eq!(spot_falloff(0.5, outer, outer), 0.0);
    }

    #[test]
    fn a_spot_sends_its_intensity_times_falloff_over_the_distance_squared() {
        let light = Light::spot_degrees(
            Vec3::new(0.0, 0.0, 2.0),
            Vec3::new(0.0, 0.0, -5.0),
            Vec3::new(3.0, 2.0, 1.0),
            10.0,
            30.0,
        )
        .unwrap()
        .checked()
        .unwrap();
        let Light::Spot {
            direction,
            cos_inner,
            cos_outer,
            ..
        } = light
        else {
            panic!("a spot");
        };
        assert_eq!(direction, -Vec3::Z);
        for (x, want_falloff) in [(0.0f32, Some(1.0f32)), (0.8, None), (3.0, Some(0.0))] {
            let p = Vec3::new(x, 0.0, 0.0);
            let d2 = 4.0 + x * x;
            let cos = 2.0 / d2.sqrt();
            let f = want_falloff.unwrap_or_else(|| {
                let t = (cos - cos_outer) / (cos_inner - cos_outer);
                t * t
            });
            match light.incident(p) {
                None => assert_eq!(f, 0.0, "at {x}"),
                Some(inc) => {
                    let want = Vec3::new(3.0, 2.0, 1.0) * f / d2;
                    assert!((inc.light - want).length() < 1e-6 * want.length(), "{x}");
                    assert!((inc.wi - (Vec3::new(0.0, 0.0, 2.0) - p).normalize()).length() < 1e-6);
                    assert_eq!(inc.position, Some(Vec3::new(0.0, 0.0, 2.0)));
                }
            }
        }
    }

    #[test]
    fn spot_cones_and_directions_are_checked() {
        let spot = |inner, outer| {
            Light::spot_degrees(Vec3::ZERO, Vec3::Z, Vec3::ONE, inner, outer)
                .and_then(Light::checked)
        };
        assert!(spot(0.0, 0.0).is_ok());
        assert!(spot(0.0, 90.0).is_ok(), "cos 90 degrees rounds below 0");
        assert!(spot(45.0, 45.0).is_ok());
        for (inner, outer) in [(-1.0, 10.0), (20.0, 10.0), (0.0, 91.0), (f32::NAN, 10.0)] {
            assert!(
                matches!(spot(inner, outer), Err(SpotError::Angles { .. })),
                "{inner} {outer}"
            );
        }
        let cosines = |cos_inner, cos_outer| Light::Spot {
            position: Vec3::ZERO,
            direction: Vec3::Z,
            color: Vec3::ONE,
            cos_inner,
            cos_outer,
            falloff: SpotFalloff::Gltf,
        };
        assert!(cosines(1.0, -4.4e-8).checked().is_ok());
        for (ci, co) in [(0.5, 0.6), (1.5, 0.5), (0.5, -0.1), (f32::NAN, 0.5)] {
            assert!(
                matches!(cosines(ci, co).checked(), Err(SpotError::Cosines { .. })),
                "{ci} {co}"
            );
        }
        for direction in [Vec3::ZERO, Vec3::new(f32::INFINITY, 0.0, 0.0)] {
            let l = Light::Spot {
                position: Vec3::ZERO,
                direction,
                color: Vec3::ONE,
                cos_inner: 1.0,
                cos_outer: 0.5,
                falloff: SpotFalloff::Smoothstep,
            };
            assert_eq!(l.checked(), Err(SpotError::Direction));
        }
    }

    #[test]
    fn punctual_powers_are_pbrt_v4_s_over_pi() {
        let i = Vec3::splat(2.0);
        let point = Light::Point {
            position: Vec3::ZERO,
            color: i,
            attenuation: Vec3::Z,
        };
        assert!((point.punctual_power(1.0) - 8.0).abs() < 1e-9);
        let spot = Light::Spot {
            position: Vec3::ZERO,
            direction: Vec3::Z,
            color: i,
            cos_inner: 1.0,
            cos_outer: 0.0,
            falloff: SpotFalloff::Smoothstep,
        };
        // 2 pi I (1 - 1/2) / pi = I.
        assert!((spot.punctual_power(1.0) - 2.0).abs() < 1e-6);
        let sun = Light::Directional {
            direction: Vec3::Z,
            color: i,
        };
        assert!((sun.punctual_power(3.0) - 18.0).abs() < 1e-5);
    }
}
