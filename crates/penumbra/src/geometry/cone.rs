//! A cone in object space: base disk of `radius` about `base` in the plane y = 0, apex at
//! `height` above it on +y; its base closed by a disk unless open.

use super::cylinder::{cap_hit, cap_sample, cap_surface, BASE, SIDE};
use super::primitive::{azimuth, nearest_quadratic_root, LocalSurface};
use crate::math::{Aabb, Ray, Vec2, Vec3};
use crate::sampling::warp::circle;
use std::f32::consts::{PI, TAU};

/// `x^2 + z^2 = (radius (1 - y / height))^2` for `0 <= y <= height` about `base`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Centre of the base.
    pub base: Vec3,
    /// Radius of the base (> 0).
    pub radius: f32,
    /// Height of the apex above the base (> 0).
    pub height: f32,
    /// No base disk.
    pub open: bool,
}

impl Cone {
    /// Nearest hit inside the ray's range (object space) and its part ([`SIDE`] or
    /// [`BASE`]).
    pub fn intersect(&self, ray: &Ray) -> Option<(f32, u32)> {
        let f = ray.origin - self.base;
        let d = ray.dir;
        // With w = h - y: x^2 + z^2 - k^2 w^2 = 0, k = r / h; in f64.
        let k = self.radius as f64 / self.height as f64;
        let k2 = k * k;
        let (fx, fz, dx, dz) = (f.x as f64, f.z as f64, d.x as f64, d.z as f64);
        let w = self.height as f64 - f.y as f64;
        let dw = -(d.y as f64);
        let a = dx * dx + dz * dz - k2 * dw * dw;
        let b = fx * dx + fz * dz - k2 * w * dw;
        let c = fx * fx + fz * fz - k2 * w * w;
        let on_nappe = |t: f32| {
            let y = f.y + t * d.y;
            (0.0..=self.height).contains(&y)
        };
        let mut best = nearest_quadratic_root(a, b, c, ray, on_nappe).map(|t| (t, SIDE));
        if !self.open {
            let limited = Ray {
                t_max: best.map_or(ray.t_max, |b| b.0),
                ..*ray
            };
            if let Some(t) = cap_hit(f, d, 0.0, self.radius, &limited) {
                best = Some((t, BASE));
            }
        }
        best
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        let r = self.radius;
        Aabb::from_points(
            self.base - Vec3::new(r, 0.0, r),
            self.base + Vec3::new(r, self.height, r),
        )
    }

    /// The surface at object-space point `p` of `part`: outward normal, uv (side: u =
    /// azimuth / 2 pi, v = height fraction, 1 at the apex; base polar).
    pub fn surface(&self, p: Vec3, part: u32) -> LocalSurface {
        let q = p - self.base;
        let mut s = if part == BASE {
            cap_surface(q, 0.0, -1.0, self.radius)
        } else {
            let (u, c, s) = azimuth(q.x, q.z);
            let (r, h) = (self.radius, self.height);
            let v = (q.y / h).clamp(0.0, 1.0);
            let rho = r * (1.0 - v);
            LocalSurface {
                p: Vec3::new(rho * c, v * h, -rho * s),
                // The gradient of x^2 + z^2 - k^2 (h - y)^2, up to scale: (h cos, r, -h sin).
                n: Vec3::new(h * c, r, -h * s).normalize(),
                uv: Vec2::new(u, v),
                dpdu: Vec3::new(-s, 0.0, -c) * (TAU * rho.max(1e-6 * r)),
                dpdv: Vec3::new(-r * c, h, r * s),
            }
        };
        s.p += self.base;
        s
    }

    /// Area of the side and of the base (0 when open).
    pub fn part_areas(&self) -> [f32; 2] {
        let r = self.radius;
        let slant = (r * r + self.height * self.height).sqrt();
        [PI * r * slant, if self.open { 0.0 } else { PI * r * r }]
    }

    /// A point of `part` uniform by area from `u`, with its outward normal.
    pub fn sample_part(&self, part: u32, u: Vec2) -> (Vec3, Vec3) {
        let (r, h) = (self.radius, self.height);
        if part == BASE {
            return (cap_sample(u, 0.0, r) + self.base, -Vec3::Y);
        }
        // The circumference shrinks linearly to the apex: density of v proportional to
        // 1 - v, so 1 - v = sqrt(1 - u.y), and 1 - u.y is uniform too.
        let one_minus_v = (1.0 - u.y).sqrt();
        let c = circle(u.x);
        let rho = r * one_minus_v;
        let q = Vec3::new(rho * c.x, (1.0 - one_minus_v) * h, -rho * c.y);
        (q + self.base, Vec3::new(h * c.x, r, -h * c.y).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const K: Cone = Cone {
        base: Vec3::new(0.0, 1.0, 2.0),
        radius: 1.0,
        height: 2.0,
        open: false,
    };

    #[test]
    fn hits_the_side_and_base_but_not_the_other_nappe() {
        // Through the axis at half height: the side where the radius is 0.5.
        let r = Ray::new(Vec3::new(-5.0, 2.0, 2.0), Vec3::X);
        let (t, part) = K.intersect(&r).unwrap();
        assert_eq!(part, SIDE);
        assert!((t - 4.5).abs() < 1e-5, "{t}");
        let up = Ray::new(Vec3::new(0.3, -3.0, 2.0), Vec3::Y);
        assert_eq!(K.intersect(&up), Some((4.0, BASE)));
        // Above the apex, where the mirrored nappe would be: nothing.
        let above = Ray::new(Vec3::new(-5.0, 4.0, 2.0), Vec3::X);
        assert_eq!(K.intersect(&above), None);
        let open = Cone { open: true, ..K };
        // Straight up the open cone from below: the inside of the side.
        let (t2, p2) = open.intersect(&up).unwrap();
        assert_eq!(p2, SIDE);
        assert!((t2 - (4.0 + 2.0 * 0.7)).abs() < 1e-5, "{t2}");
    }

    #[test]
    fn normals_and_uvs_are_the_closed_forms() {
        for k in 0..50 {
            let phi = k as f32 * 0.41 - 3.1;
            let v = (k as f32 * 0.019) % 0.99;
            let rho = 1.0 - v;
            let p = K.base + Vec3::new(rho * phi.cos(), 2.0 * v, -rho * phi.sin());
            let s = K.surface(p, SIDE);
            // Unit normal of a cone of half-angle atan(r / h): (cos a cos phi, sin a, ..).
            let n = Vec3::new(2.0 * phi.cos(), 1.0, -2.0 * phi.sin()) / 5f32.sqrt();
            assert!((s.n - n).length() < 1e-5);
            assert!((s.p - p).length() < 1e-5);
            assert!((s.uv.y - v).abs() < 1e-5);
            let u = (phi / TAU).rem_euclid(1.0);
            let du = (s.uv.x - u).abs();
            assert!(du.min(1.0 - du) < 1e-5);
            assert!(s.dpdu.cross(s.dpdv).normalize().dot(n) > 0.9999);
            // dp/dv moves along the generator to the apex.
            let apex = K.base + Vec3::new(0.0, 2.0, 0.0);
            assert!((p + s.dpdv * (1.0 - v) - apex).length() < 1e-4);
        }
    }
}
