//! Light sources, in world space.

mod bounds;
pub mod bvh;
mod emitter;
mod envmap;
pub mod planar;

pub use bounds::{emitter_power, LightBounds};
pub use emitter::{polygon_irradiance, sphere_irradiance, Emitter, EmitterPoint, EmitterShape};
pub use envmap::{EnvSample, EnvironmentLight, MAX_ENVIRONMENT_SIDE, UNIFORM_SPHERE_PDF};

use crate::math::Vec3;

/// A light, one of a closed set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A point light with OpenGL attenuation 1 / (c0 + c1 d + c2 d^2).
    Point {
        /// Position.
        position: Vec3,
        /// Colour L.
        color: Vec3,
        /// (c0, c1, c2).
        attenuation: Vec3,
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
            Light::Directional { .. } => "directional",
            Light::Quad { .. } => "quad",
        }
    }
}
