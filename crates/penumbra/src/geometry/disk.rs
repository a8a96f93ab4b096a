//! A disk in object space (`disk`): centre, unit normal and radius, with an optional hole
//! about the centre (pbrt-v4's `innerradius`: an annulus) and an optional cut in azimuth
//! (pbrt-v4's `phimax`: the sector from the tangent toward the bitangent).

use super::primitive::LocalSurface;
use crate::math::{orthonormal_basis, Aabb, Ray, Vec2, Vec3};
use crate::sampling::warp::circle;
use std::f32::consts::{PI, TAU};

/// The points of the plane through `center` normal to `normal` within `radius` of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    /// Centre.
    pub center: Vec3,
    /// Unit normal: the side that is front (and emits).
    pub normal: Vec3,
    /// Radius (> 0).
    pub radius: f32,
    /// Radius of the hole about the centre, `0 <= inner_radius < radius` (0: none).
    pub inner_radius: f32,
    /// The sector kept, in radians from the tangent toward the bitangent, `0 < phi_max <= 2
    /// pi` (2 pi: the whole disk).
    pub phi_max: f32,
    /// The frame's first axis (azimuth 0), from [`orthonormal_basis`] of the normal.
    pub tangent: Vec3,
    /// The frame's second axis (azimuth 1/4).
    pub bitangent: Vec3,
}

impl Disk {
    /// The disk about `center` with unit `normal` and `radius`.
    pub fn new(center: Vec3, normal: Vec3, radius: f32) -> Disk {
        let (tangent, bitangent) = orthonormal_basis(normal);
        Disk {
            center,
            normal,
            radius,
            inner_radius: 0.0,
            phi_max: TAU,
            tangent,
            bitangent,
        }
    }

    /// The same disk cut to the sector of azimuths `0..phi_max` (radians) measured from
    /// `tangent` toward `bitangent` (orthogonal unit vectors in its plane: the frame is the
    /// caller's, so that a disk facing either way keeps its azimuths); `None` unless `0 <
    /// phi_max <= 2 pi` and the frame is such.
    pub fn with_sector(self, tangent: Vec3, bitangent: Vec3, phi_max: f32) -> Option<Disk> {
        let n = self.normal;
        let frame = tangent.is_normalized()
            && bitangent.is_normalized()
            && tangent.dot(n).abs() < 1e-5
            && bitangent.dot(n).abs() < 1e-5
            && tangent.dot(bitangent).abs() < 1e-5;
        (frame && phi_max > 0.0 && phi_max <= TAU).then_some(Disk {
            phi_max,
            tangent,
            bitangent,
            ..self
        })
    }

    /// The azimuth of in-plane coordinates (x, y) in [0, 2 pi).
    #[inline]
    fn azimuth(x: f32, y: f32) -> f32 {
        let phi = y.atan2(x);
        if phi < 0.0 {
            phi + TAU
        } else {
            phi
        }
    }

    /// The same disk with a hole of radius `inner` about its centre; `None` unless
    /// `0 <= inner < radius` (a hole as large as the disk leaves nothing).
    pub fn with_inner_radius(self, inner: f32) -> Option<Disk> {
        (inner >= 0.0 && inner < self.radius).then_some(Disk {
            inner_radius: inner,
            ..self
        })
    }

    /// Nearest hit inside the ray's range (either side).
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        let denom = self.normal.dot(ray.dir);
        if denom == 0.0 {
            return None;
        }
        let t = self.normal.dot(self.center - ray.origin) / denom;
        if !(t > ray.t_min && t < ray.t_max) {
            return None;
        }
        let q = ray.at(t) - self.center;
        // The component off the plane is rounding: measure within the plane.
        let (x, y) = (q.dot(self.tangent), q.dot(self.bitangent));
        let r2 = x * x + y * y;
        let within = r2 <= self.radius * self.radius && r2 >= self.inner_radius * self.inner_radius;
        (within && (self.phi_max >= TAU || Disk::azimuth(x, y) <= self.phi_max)).then_some(t)
    }

    /// Bounding box: per axis, the centre +- radius * sqrt(1 - n_axis^2).
    pub fn bounds(&self) -> Aabb {
        let n = self.normal;
        let e = (Vec3::ONE - n * n).max(Vec3::ZERO).map(f32::sqrt) * self.radius;
        Aabb::from_points(self.center - e, self.center + e)
    }

    /// The surface at `p`: projected onto the plane; polar uv (u the azimuth from the
    /// tangent toward the bitangent / 2 pi, v the distance from the centre / radius).
    pub fn surface(&self, p: Vec3) -> LocalSurface {
        let q = p - self.center;
        let (x, y) = (q.dot(self.tangent), q.dot(self.bitangent));
        let rho = (x * x + y * y).sqrt();
        let (c, s) = if rho > 0.0 {
            (x / rho, y / rho)
        } else {
            (1.0, 0.0)
        };
        let phi = s.atan2(c);
        // u = phi / phi_max, as pbrt-v4's; the whole disk's phi_max is 2 pi exactly.
        let u = if phi < 0.0 {
            phi / self.phi_max + TAU / self.phi_max
        } else {
            phi / self.phi_max
        };
        let radial = self.tangent * c + self.bitangent * s;
        let around = self.bitangent * c - self.tangent * s;
        LocalSurface {
            p: self.center + self.tangent * x + self.bitangent * y,
            n: self.normal,
            uv: Vec2::new(if u >= 1.0 { 0.0 } else { u }, (rho / self.radius).min(1.0)),
            dpdu: around * (self.phi_max * rho.max(1e-6 * self.radius)),
            dpdv: radial * self.radius,
        }
    }

    /// Area.
    pub fn area(&self) -> f32 {
        let whole = PI * (self.radius * self.radius - self.inner_radius * self.inner_radius);
        if self.phi_max < TAU {
            whole * (self.phi_max / TAU)
        } else {
            whole
        }
    }

    /// A point uniform by area from `u`, with the normal.
    pub fn sample(&self, u: Vec2) -> (Vec3, Vec3) {
        let rho = if self.inner_radius > 0.0 {
            let (r2, i2) = (
                self.radius * self.radius,
                self.inner_radius * self.inner_radius,
            );
            (i2 + u.x * (r2 - i2)).sqrt()
        } else {
            self.radius * u.x.sqrt()
        };
        let c = if self.phi_max < TAU {
            circle(u.y * (self.phi_max / TAU))
        } else {
            circle(u.y)
        };
        (
            self.center + (self.tangent * c.x + self.bitangent * c.y) * rho,
            self.normal,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sector_is_hit_and_sampled_within_its_azimuths_only() {
        let n = -Vec3::Z;
        let d = Disk::new(Vec3::ZERO, n, 1.0)
            .with_sector(Vec3::X, Vec3::Y, 0.5 * PI)
            .unwrap();
        assert!((d.area() - 0.25 * PI).abs() < 1e-6);
        for (deg, hit) in [
            (10.0f32, true),
            (80.0, true),
            (100.0, false),
            (270.0, false),
        ] {
            let a = deg.to_radians();
            let p = Vec3::new(a.cos(), a.sin(), 0.0) * 0.5;
            assert_eq!(
                d.intersect(&Ray::new(p + Vec3::Z, -Vec3::Z)).is_some(),
                hit,
                "{deg}"
            );
            if hit {
                assert!((d.surface(p).uv.x - deg / 90.0).abs() < 1e-4, "{deg}");
            }
        }
        for k in 0..100 {
            let (q, _) = d.sample(Vec2::new(0.5, k as f32 / 100.0));
            assert!(q.x >= -1e-6 && q.y >= -1e-6, "{q}");
        }
        let whole = Disk::new(Vec3::ZERO, n, 1.0);
        assert!(whole.with_sector(Vec3::Z, Vec3::Y, 1.0).is_none());
        assert!(whole.with_sector(Vec3::X, Vec3::Y, 0.0).is_none());
        assert!(whole.with_sector(Vec3::X, Vec3::X, 1.0).is_none());
    }

    #[test]
    fn an_annulus_is_hit_and_sampled_between_its_radii_only() {
        let n = Vec3::new(0.0, 0.6, 0.8);
        let d = Disk::new(Vec3::new(0.5, 0.0, 0.0), n, 2.0)
            .with_inner_radius(0.8)
            .unwrap();
        assert!(Disk::new(Vec3::ZERO, n, 1.0)
            .with_inner_radius(1.0)
            .is_none());
        assert!(Disk::new(Vec3::ZERO, n, 1.0)
            .with_inner_radius(-0.1)
            .is_none());
        assert!((d.area() - PI * (4.0 - 0.64)).abs() < 1e-5);
        for (rho, hit) in [
            (0.0, false),
            (0.79, false),
            (0.81, true),
            (1.99, true),
            (2.01, false),
        ] {
            let p = d.center + d.tangent * (rho * 0.6) + d.bitangent * (rho * 0.8);
            assert_eq!(
                d.intersect(&Ray::new(p + n, -n)).is_some(),
                hit,
                "rho {rho}"
            );
        }
        // Uniform by area: the fraction of samples within radius rho is (rho^2 - ri^2) / (R^2 - ri^2).
        let (count, mut within) = (20_000, 0);
        for k in 0..count {
            let u = Vec2::new((k as f32 + 0.5) / count as f32, (k * 7 % 13) as f32 / 13.0);
            let rho = (d.sample(u).0 - d.center).length();
            assert!((0.8 - 1e-5..=2.0 + 1e-5).contains(&rho), "{rho}");
            within += (rho < 1.4) as usize;
        }
        let want = (1.96 - 0.64) / (4.0 - 0.64);
        assert!((within as f32 / count as f32 - want).abs() < 1e-3);
    }

    #[test]
    fn hit_inside_the_rim_only_and_polar_uv() {
        let n = Vec3::new(1.0, 2.0, 2.0) / 3.0;
        let d = Disk::new(Vec3::new(1.0, 0.0, 0.0), n, 2.0);
        let r = Ray::new(d.center + n * 5.0, -n);
        assert!((d.intersect(&r).unwrap() - 5.0).abs() < 1e-5);
        let rim = d.center + d.tangent * 2.01;
        assert!(d.intersect(&Ray::new(rim + n, -n)).is_none());
        for k in 0..40 {
            let (phi, rho) = (k as f32 * 0.157, 0.05 * k as f32);
            let p = d.center + (d.tangent * phi.cos() + d.bitangent * phi.sin()) * rho;
            let s = d.surface(p);
            assert_eq!(s.n, n);
            assert!((s.uv.y - rho / 2.0).abs() < 1e-5);
            if rho > 0.0 {
                let du = (s.uv.x - (phi / TAU).rem_euclid(1.0)).abs();
                assert!(du.min(1.0 - du) < 1e-5, "{k}");
            }
            let (q, _) = d.sample(Vec2::new(k as f32 / 40.0, 0.3));
            assert!(((q - d.center).dot(n)).abs() < 1e-5);
        }
        let b = d.bounds();
        for k in 0..100 {
            let (q, _) = d.sample(Vec2::new(1.0 - 1e-7, k as f32 / 100.0));
            assert!(q.cmpge(b.min - 1e-5).all() && q.cmple(b.max + 1e-5).all());
        }
    }
}
