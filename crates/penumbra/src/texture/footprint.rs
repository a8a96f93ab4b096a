//! Texture footprints from ray cones (Akenine-Moller et al., "Texture Level of Detail
//! Strategies for Real-Time Ray Tracing", Ray Tracing Gems, 2019, and "Improved Shader and
//! Texture Level of Detail Using Ray Cones", JCGT 10(1), 2021).
//!
//! A [`RayCone`] follows each path: its `width` at the current vertex and its `spread`, the
//! full cone angle. From a pinhole camera the cone starts at width 0 with the angle that one
//! pixel subtends, from an orthographic one at the pixel's world size with no spread
//! ([`RayCone::parallel`]); it widens by `spread * t` along a segment; a curved mirror widens
//! its spread.
//! At a hit the width, the cosine between the ray and the normal, and the surface's uv area
//! per world area give a [`Footprint`]: the width of the cone's cross-section on the surface
//! measured in uv units, which each texture turns into a MIP level (see
//! [`super::MipImage::lod`]).
//!
//! After a diffuse or glossy bounce the cone has no single direction to follow. Our model
//! (in the spirit of pbrt-v4's approximation of every footprint by the camera's):
//! [`RayCone::after_non_specular`] keeps the width and spreads again at the camera's pixel
//! spread angle, as if the bounce were seen by a pixel from where it is. It is a model, not
//! a derivation: wide enough to stop texture aliasing on secondary hits, narrow enough not to
//! blur textures seen in glossy reflections beyond what a pixel would. Under an orthographic
//! camera that spread is 0, so a bounce keeps the width it arrived with (pbrt-v4's
//! orthographic camera likewise gives every vertex the pixel's world size).

use crate::math::{Vec2, Vec3};

/// A cone about a ray: its width at the ray's origin (world units) and its spread, the full
/// angle between opposite sides (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayCone {
    /// The cone's diameter at the ray's origin.
    pub width: f32,
    /// The full angle of the cone; the width grows by `spread` per unit distance.
    pub spread: f32,
}

impl RayCone {
    /// The spread angle of one pixel of a pinhole camera with vertical field of view
    /// `fov_y_radians` over `image_height` pixels: atan(2 tan(fov_y / 2) / height), the
    /// Ray Tracing Gems formula (the angle whose tangent is one pixel's height on the image
    /// plane at distance 1).
    pub fn pixel_spread(fov_y_radians: f32, image_height: u32) -> f32 {
        let pixel = 2.0 * (0.5 * fov_y_radians as f64).tan() / f64::from(image_height.max(1));
        pixel.atan() as f32
    }

    /// The cone of a camera ray: width 0 at the eye (a pinhole), spreading by `spread` (from
    /// [`RayCone::pixel_spread`]).
    pub fn camera(spread: f32) -> RayCone {
        RayCone { width: 0.0, spread }
    }

    /// The cone of an orthographic camera ray: `width` (a pixel's side in world units) at
    /// every distance, as the rays of neighbouring pixels are parallel.
    pub fn parallel(width: f32) -> RayCone {
        RayCone { width, spread: 0.0 }
    }

    /// The cone's width at distance `t` along the ray: width + spread t (the small-angle
    /// form that both papers use).
    #[inline]
    pub fn width_at(self, t: f32) -> f32 {
        self.width + self.spread * t
    }

    /// The cone at distance `t` along the ray: wider by `spread * t`, spreading as before.
    #[inline]
    pub fn advance(self, t: f32) -> RayCone {
        RayCone {
            width: self.width_at(t),
            spread: self.spread,
        }
    }

    /// The cone reflected by a curved mirror at a hit this cone has been advanced to, with
    /// the surface's `curvature` (1 / radius; see [`triangle_curvature`]) and `cos_theta`
    /// the cosine between the ray and the normal.
    ///
    /// The footprint is width / |cos| long in the plane of incidence, and over it the normal
    /// turns by |curvature| times that (the 2021 paper's arc-length estimate, in its
    /// small-angle form). A mirror turns the reflected ray twice as far as its normal, so the
    /// spread grows by 2 |curvature| width / |cos|: the divergence of exactly reflected edge
    /// rays (tested). The paper's signed rule narrows the cone at a concave mirror; we only
    /// widen, as an over-blurred texture beyond a focus is better than an aliased one.
    /// `|cos|` is taken as at least 1e-4 so that a grazing hit stays finite.
    #[inline]
    pub fn reflect_curved(self, curvature: f32, cos_theta: f32) -> RayCone {
        let cos = cos_theta.abs().max(1e-4);
        RayCone {
            width: self.width,
            spread: self.spread + 2.0 * curvature.abs() * self.width.abs() / cos,
        }
    }

    /// The cone leaving a diffuse or glossy bounce under our model (see the module docs):
    /// the width it arrived with, spreading again at `pixel_spread`.
    #[inline]
    pub fn after_non_specular(self, pixel_spread: f32) -> RayCone {
        RayCone {
            width: self.width,
            spread: pixel_spread,
        }
    }

    /// The footprint of this cone (advanced to the hit) on a surface: see
    /// [`Footprint::new`].
    #[inline]
    pub fn footprint(self, cos_theta: f32, uv_area_per_world_area: f32) -> Footprint {
        Footprint::new(self.width, cos_theta, uv_area_per_world_area)
    }
}

/// The width of a lookup's footprint in uv units, as a base-2 logarithm: the ray-cone
/// paper's level of detail before the texture's own size is added.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// log2 of the footprint's width in uv units; negative infinity for a point.
    pub log2_uv_width: f32,
}

impl Footprint {
    /// A point: every texture reads its level 0 (MIP mapping off).
    pub const POINT: Footprint = Footprint {
        log2_uv_width: f32::NEG_INFINITY,
    };

    /// The footprint of a cone of `cone_width` (at the hit) meeting a surface at `cos_theta`
    /// to its normal, where the surface's parameterisation maps world area to uv area by
    /// `uv_area_per_world_area`:
    /// log2_uv_width = log2(width / |cos|) + 0.5 log2(uv area / world area).
    ///
    /// The cross-section is stretched by 1 / |cos| on the surface, and one world unit is
    /// sqrt(ratio) uv units across (isotropically; see [`triangle_uv_area_ratio`] and
    /// [`sphere_uv_area_ratio`]). A zero width or ratio gives [`Footprint::POINT`], a
    /// grazing hit or an infinite ratio the coarsest level; NaN gives a point.
    #[inline]
    pub fn new(cone_width: f32, cos_theta: f32, uv_area_per_world_area: f32) -> Footprint {
        let log2 =
            (cone_width.abs() / cos_theta.abs()).log2() + 0.5 * uv_area_per_world_area.abs().log2();
        if log2.is_nan() {
            Footprint::POINT
        } else {
            Footprint {
                log2_uv_width: log2,
            }
        }
    }

    /// Whether this is [`Footprint::POINT`] (or narrower than any texel could be).
    #[inline]
    pub fn is_point(self) -> bool {
        self.log2_uv_width == f32::NEG_INFINITY
    }
}

/// The uv area per world area of a triangle with vertices `p` and texture coordinates `uv`:
/// |uv edge cross| / |world edge cross|, constant over the triangle.
pub fn triangle_uv_area_ratio(p: [Vec3; 3], uv: [Vec2; 3]) -> f32 {
    let world = (p[1] - p[0]).cross(p[2] - p[0]).length();
    let texture = (uv[1] - uv[0]).perp_dot(uv[2] - uv[0]).abs();
    texture / world
}

/// The uv area per world area of a sphere of `radius` under its natural parameterisation
/// u = phi / 2 pi, v = theta / pi, at polar angle theta (`sin_theta` = sin theta):
/// du dv = dphi dtheta / (2 pi^2) over dA = radius^2 sin theta dtheta dphi.
pub fn sphere_uv_area_ratio(radius: f32, sin_theta: f32) -> f32 {
    let pi = std::f32::consts::PI;
    1.0 / (2.0 * pi * pi * radius * radius * sin_theta.abs())
}

/// A triangle's curvature from its vertex normals: the mean over its three edges of
/// (n_j - n_i) . (p_j - p_i) / |p_j - p_i|^2, the normal's turn per unit length along each
/// edge (the triangle estimate of the 2021 paper). Exactly 1 / r for a triangle on a sphere
/// of radius r with the sphere's normals; 0 for flat shading; positive where the normals
/// diverge (convex), negative where they converge. Edges of zero length are left out.
pub fn triangle_curvature(p: [Vec3; 3], n: [Vec3; 3]) -> f32 {
    let mut sum = 0.0;
    let mut edges = 0;
    for (i, j) in [(0, 1), (1, 2), (2, 0)] {
        let dp = p[j] - p[i];
        let length2 = dp.length_squared();
        if length2 > 0.0 {
            sum += (n[j] - n[i]).dot(dp) / length2;
            edges += 1;
        }
    }
    if edges == 0 {
        0.0
    } else {
        sum / edges as f32
    }
}

#[cfg(test)]
mod tests;
