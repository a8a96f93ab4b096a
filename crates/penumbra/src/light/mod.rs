//! Light sources, in world space: the course's lights (`Light`, of which point, spot and
//! directional lights are punctual: `punctual.rs`), area emitters and the environment.

mod bounds;
pub mod bvh;
mod emitter;
mod envmap;
pub mod planar;
mod punctual;

pub use bounds::{emitter_power, LightBounds};
pub use emitter::{polygon_irradiance, sphere_irradiance, Emitter, EmitterPoint, EmitterShape};
pub use envmap::{EnvImage, EnvSample, EnvironmentLight, MAX_ENVIRONMENT_SIDE, UNIFORM_SPHERE_PDF};
pub use punctual::{Incident, SpotError, SpotFalloff};

use crate::math::Vec3;

/// A light, one of a closed set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A point light with OpenGL attenuation 1 / (c0 + c1 d + c2 d^2); with (0, 0, 1), a
    /// physical point light of radiant intensity `color` (W/sr).
    Point {
        /// Position.
        position: Vec3,
        /// Colour L.
        color: Vec3,
        /// (c0, c1, c2).
        attenuation: Vec3,
    },
    /// A spot light (KHR_lights_punctual's, pbrt-v4's): radiant intensity `color` inside the
    /// inner cone, fading as `falloff` says to nothing at the outer cone, and falling off
    /// with the inverse square of the distance. Made by [`Light::spot_degrees`] or directly;
    /// [`Light::checked`] says what a scene accepts.
    Spot {
        /// Position.
        position: Vec3,
        /// Unit direction the light shines along (the cones' axis).
        direction: Vec3,
        /// Radiant intensity on the axis, W/sr.
        color: Vec3,
        /// Cosine of the inner cone's half-angle (full intensity within it).
        cos_inner: f32,
        /// Cosine of the outer cone's half-angle (no light beyond it); at most `cos_inner`.
        cos_outer: f32,
        /// How it fades between the cones.
        falloff: SpotFalloff,
    },
    /// A light at infinity; `direction` points toward the light (unit length).
    Directional {
        /// Unit direction to the light.
        direction: Vec3,
        /// Colour L.
        color: Vec3,
    },
    /// The course's one-sided parallelogram light with constant radiance.
    Quad {
        /// Corner a.
        corner: Vec3,
        /// Edge a -> b.
        edge_ab: Vec3,
        /// Edge a -> c.
        edge_ac: Vec3,
        /// Emitted radiance.
        radiance: Vec3,
    },
}

impl Light {
    /// Distance-based attenuation factor of a point light (1 for others).
    #[inline]
    pub fn attenuation_at(attenuation: Vec3, d: f32) -> f32 {
        1.0 / (attenuation.x + attenuation.y * d + attenuation.z * d * d)
    }

    /// A short name for reports.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Light::Point { .. } => "point",
            Light::Spot { .. } => "spot",
            Light::Directional { .. } => "directional",
            Light::Quad { .. } => "quad",
        }
    }
}
