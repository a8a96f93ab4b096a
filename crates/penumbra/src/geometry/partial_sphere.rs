//! A sphere clipped as pbrt-v4's `sphere` with `zmin`, `zmax` and `phimax`, in penumbra's
//! primitive frame: the axis is +y (pbrt's +z) and the azimuth `phi = atan2(-z, x)` about it,
//! the cylinder's, which the pbrt reader's turn onto +z makes pbrt's `atan2(y, x)`.

use super::primitive::{nearest_quadratic_root, LocalSurface};
use crate::math::{Aabb, Ray, Vec2, Vec3};
use crate::sampling::warp::circle;
use std::f32::consts::{FRAC_PI_2, TAU};

/// The points of the sphere of `radius` about `center` with `y_min <= y - center.y <= y_max`
/// and azimuth `phi <= phi_max`. Whole spheres are not stored this way ([`super::Sphere`]
/// keeps their fast paths); [`PartialSphere::new`] says which clips are whole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartialSphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (> 0).
    pub radius: f32,
    /// Lowest height kept, relative to the centre, in [-radius, radius].
    pub y_min: f32,
    /// Highest height kept, relative to the centre, in [y_min, radius].
    pub y_max: f32,
    /// Largest azimuth kept, radians in [0, 2 pi].
    pub phi_max: f32,
    /// The polar angle from +y at `y_min` (pbrt's `thetaZMin`, the larger one).
    theta_at_min: f32,
    /// The polar angle from +y at `y_max` (pbrt's `thetaZMax`).
    theta_at_max: f32,
}

/// The azimuth `atan2(-z, x)` in [0, 2 pi): counter-clockwise seen from +y, from +x (pbrt's
/// `atan2(y, x)` once its +z is turned onto +y), the angle pbrt's `phimax` bounds.
#[inline]
pub(super) fn phi_of(x: f32, z: f32) -> f32 {
    let phi = (-z).atan2(x);
    if phi < 0.0 {
        phi + TAU
    } else {
        phi
    }
}

impl PartialSphere {
    /// The sphere of `radius` about `center` clipped to heights `y_min..y_max` (relative to
    /// the centre) and azimuths up to `phi_max_degrees`, with pbrt-v4's clamps: the heights
    /// are ordered and clamped to [-radius, radius], the angle clamped to [0, 360].
    pub fn new(center: Vec3, radius: f32, y_min: f32, y_max: f32, phi_max_degrees: f32) -> Self {
        let (lo, hi) = (y_min.min(y_max), y_min.max(y_max));
        // max and min rather than clamp, which panics on a radius that is not positive.
        let (lo, hi) = (lo.max(-radius).min(radius), hi.max(-radius).min(radius));
        PartialSphere {
            center,
            radius,
            y_min: lo,
            y_max: hi,
            phi_max: phi_max_degrees.clamp(0.0, 360.0).to_radians(),
            theta_at_min: (lo / radius).clamp(-1.0, 1.0).acos(),
            theta_at_max: (hi / radius).clamp(-1.0, 1.0).acos(),
        }
    }

    /// True when nothing is clipped: the whole sphere.
    pub fn is_whole(&self) -> bool {
        self.y_min <= -self.radius && self.y_max >= self.radius && self.phi_max >= TAU
    }

    /// Whether the point `q` of the sphere (relative to the centre) survives the clips, as
    /// pbrt-v4 tests them: the heights only where they cut, the azimuth always.
    #[inline]
    fn keeps(&self, q: Vec3) -> bool {
        let r = self.radius;
        let q = q * (r / q.length());
        if (self.y_min > -r && q.y < self.y_min) || (self.y_max < r && q.y > self.y_max) {
            return false;
        }
        let (x, z) = pole_safe(q, r);
        phi_of(x, z) <= self.phi_max
    }

    /// Nearest hit inside the ray's range (object space): the near root, or the far one if
    /// the near one is clipped away (so the inside shows through the opening).
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        let f = ray.origin - self.center;
        let d = ray.dir;
        let (f64x, d64) = (f.as_dvec3(), d.as_dvec3());
        let r = self.radius as f64;
        let a = d64.length_squared();
        let b = f64x.dot(d64);
        let c = f64x.length_squared() - r * r;
        nearest_quadratic_root(a, b, c, ray, |t| self.keeps(f + d * t))
    }

    /// Bounding box: the clipped heights, and across the axis the box of the annular sector
    /// the surface projects to (azimuths `0..phi_max`, between the narrowest and the widest
    /// circle the heights keep): its ends on both circles and the quarter turns it contains
    /// on the widest.
    pub fn bounds(&self) -> Aabb {
        let r = self.radius;
        let rho = |y: f32| (r * r - y * y).max(0.0).sqrt();
        let widest = if self.y_min <= 0.0 && self.y_max >= 0.0 {
            r
        } else {
            rho(self.y_min.abs().min(self.y_max.abs()))
        };
        let narrowest = rho(self.y_min.abs().max(self.y_max.abs()));
        let mut lo = Vec2::INFINITY;
        let mut hi = Vec2::NEG_INFINITY;
        let mut grow = |phi: f32, radius: f32| {
            let p = Vec2::new(phi.cos(), -phi.sin()) * radius;
            (lo, hi) = (lo.min(p), hi.max(p));
        };
        for phi in [0.0, self.phi_max] {
            grow(phi, narrowest);
            grow(phi, widest);
        }
        for k in 1..4 {
            let phi = k as f32 * FRAC_PI_2;
            if phi <= self.phi_max {
                grow(phi, widest);
            }
        }
        // cos and sin are rounded: a hair outward keeps the box conservative.
        let pad = 1e-6 * r;
        Aabb::from_points(
            self.center + Vec3::new(lo.x - pad, self.y_min, lo.y - pad),
            self.center + Vec3::new(hi.x + pad, self.y_max, hi.y + pad),
        )
    }

    /// The surface at object-space point `p`: reprojected onto the sphere, the outward
    /// normal, pbrt-v4's uv (u = phi / phi_max, v = (theta - theta(y_min)) / (theta(y_max) -
    /// theta(y_min)), theta the polar angle from +y) and its derivatives.
    pub fn surface(&self, p: Vec3) -> LocalSurface {
        let r = self.radius;
        let q = p - self.center;
        let q = q * (r / q.length());
        let (x, z) = pole_safe(q, r);
        let phi = phi_of(x, z);
        let cos_theta = (q.y / r).clamp(-1.0, 1.0);
        let theta = cos_theta.acos();
        let span = self.theta_at_max - self.theta_at_min;
        let rho = (x * x + z * z).sqrt();
        LocalSurface {
            p: self.center + q,
            n: q / r,
            uv: Vec2::new(phi / self.phi_max, (theta - self.theta_at_min) / span),
            // d/dphi of (rho cos phi, y, -rho sin phi), times dphi/du = phi_max.
            dpdu: Vec3::new(z, 0.0, -x) * self.phi_max,
            // d/dtheta of (r sin t cos phi, r cos t, -r sin t sin phi), times dtheta/dv.
            dpdv: Vec3::new(q.y * x / rho, -rho, q.y * z / rho) * span,
        }
    }

    /// Area: `phi_max r (y_max - y_min)` (Archimedes: a sphere's zone has the area of the
    /// cylinder's band of the same height).
    pub fn area(&self) -> f32 {
        self.phi_max * self.radius * (self.y_max - self.y_min)
    }

    /// A point uniform by area from `u`, with its outward normal: uniform in height and
    /// azimuth, which is uniform in area (the same Archimedes).
    pub fn sample(&self, u: Vec2) -> (Vec3, Vec3) {
        let r = self.radius;
        let y = self.y_min + u.x * (self.y_max - self.y_min);
        let rho = (r * r - y * y).max(0.0).sqrt();
        let c = circle(u.y * self.phi_max / TAU);
        let q = Vec3::new(rho * c.x, y, -rho * c.y);
        (self.center + q, q / r)
    }
}

/// `(x, z)` of `q`, nudged off the axis as pbrt-v4 does at the poles, where the azimuth is
/// undefined: phi 0 there, and dp/du finite.
#[inline]
fn pole_safe(q: Vec3, r: f32) -> (f32, f32) {
    if q.x == 0.0 && q.z == 0.0 {
        (1e-5 * r, 0.0)
    } else {
        (q.x, q.z)
    }
}

#[cfg(test)]
#[path = "partial_sphere_tests.rs"]
mod tests;
