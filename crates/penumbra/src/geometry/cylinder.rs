//! A cylinder in object space: axis along +y from the centre of its base, capped or open, and
//! open ones cut to azimuths `0..phi_max` as pbrt-v4's `phimax` cuts them.

use super::partial_sphere::phi_of;
use super::primitive::{azimuth, nearest_quadratic_root, LocalSurface};
use crate::math::{Aabb, Ray, Vec2, Vec3};
use crate::sampling::warp::circle;
use std::f32::consts::{PI, TAU};

/// Part of a hit on a [`Cylinder`] or a cone: the side.
pub const SIDE: u32 = 0;
/// Part of a hit on a [`Cylinder`] or a cone: the base (y = 0, facing -y).
pub const BASE: u32 = 1;
/// Part of a hit on a [`Cylinder`]: the top cap (y = height, facing +y).
pub const TOP: u32 = 2;

/// `x^2 + z^2 = radius^2` for `0 <= y <= height` about `base`, with disks closing both ends
/// unless `open`; an open one keeps only the azimuths `atan2(-z, x)` in `0..phi_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Centre of the base.
    pub base: Vec3,
    /// Radius (> 0).
    pub radius: f32,
    /// Height along +y (> 0).
    pub height: f32,
    /// No caps: a tube.
    pub open: bool,
    /// Largest azimuth kept, radians in (0, 2 pi]: 2 pi (nothing cut) unless open.
    pub phi_max: f32,
}

/// Ray parameter where the ray meets the plane `y = y0` (object space, relative to the
/// base) inside the disk of `radius`, within the ray's range.
#[inline]
pub(super) fn cap_hit(f: Vec3, d: Vec3, y0: f32, radius: f32, ray: &Ray) -> Option<f32> {
    if d.y == 0.0 {
        return None;
    }
    let t = (y0 - f.y) / d.y;
    if !(t > ray.t_min && t < ray.t_max) {
        return None;
    }
    let (x, z) = (f.x + t * d.x, f.z + t * d.z);
    (x * x + z * z <= radius * radius).then_some(t)
}

/// The surface of a disk cap at height `y0` facing `ny` (+1 or -1), at `q` relative to the
/// base: polar uv (u the azimuth / 2 pi, v the distance from the axis / radius).
pub(super) fn cap_surface(q: Vec3, y0: f32, ny: f32, radius: f32) -> LocalSurface {
    let rho = (q.x * q.x + q.z * q.z).sqrt();
    let (u, c, s) = azimuth(q.x, q.z);
    // At the centre the azimuth is undefined: keep dp/du finite and non-zero.
    let rho_d = rho.max(1e-6 * radius);
    LocalSurface {
        p: Vec3::new(q.x, y0, q.z),
        n: Vec3::new(0.0, ny, 0.0),
        uv: Vec2::new(u, (rho / radius).min(1.0)),
        dpdu: Vec3::new(-s, 0.0, -c) * (TAU * rho_d),
        dpdv: Vec3::new(c, 0.0, -s) * radius,
    }
}

/// A point uniform on the disk of `radius` at height `y0`, relative to the base.
#[inline]
pub(super) fn cap_sample(u: Vec2, y0: f32, radius: f32) -> Vec3 {
    let rho = radius * u.x.sqrt();
    let c = circle(u.y);
    Vec3::new(rho * c.x, y0, -rho * c.y)
}

impl Cylinder {
    /// Nearest hit inside the ray's range (ray in object space) and its part ([`SIDE`],
    /// [`BASE`], [`TOP`]).
    pub fn intersect(&self, ray: &Ray) -> Option<(f32, u32)> {
        let f = ray.origin - self.base;
        let d = ray.dir;
        // The side: (fx + t dx)^2 + (fz + t dz)^2 = r^2, in f64 without cancellation.
        let (fx, fz, dx, dz) = (f.x as f64, f.z as f64, d.x as f64, d.z as f64);
        let r = self.radius as f64;
        let a = dx * dx + dz * dz;
        let b = fx * dx + fz * dz;
        let c = fx * fx + fz * fz - r * r;
        let cut = self.phi_max < TAU;
        let in_height = |t: f32| {
            let y = f.y + t * d.y;
            (0.0..=self.height).contains(&y)
                && (!cut || phi_of(f.x + t * d.x, f.z + t * d.z) <= self.phi_max)
        };
        let mut best = nearest_quadratic_root(a, b, c, ray, in_height).map(|t| (t, SIDE));
        if !self.open {
            for (y0, part) in [(0.0, BASE), (self.height, TOP)] {
                let limited = Ray {
                    t_max: best.map_or(ray.t_max, |b| b.0),
                    ..*ray
                };
                if let Some(t) = cap_hit(f, d, y0, self.radius, &limited) {
                    best = Some((t, part));
                }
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

    /// The surface at object-space point `p` of part `part`: reprojected onto the surface,
    /// outward normal, uv (side: u = azimuth / 2 pi, v = height fraction; caps polar).
    pub fn surface(&self, p: Vec3, part: u32) -> LocalSurface {
        let q = p - self.base;
        let mut s = match part {
            BASE => cap_surface(q, 0.0, -1.0, self.radius),
            TOP => cap_surface(q, self.height, 1.0, self.radius),
            _ => {
                let (u, c, s) = azimuth(q.x, q.z);
                // Cut: pbrt's u = phi / phi_max (the whole turn keeps its own u).
                let u = match self.phi_max < TAU {
                    true => phi_of(q.x, q.z) / self.phi_max,
                    false => u,
                };
                let y = q.y.clamp(0.0, self.height);
                let r = self.radius;
                LocalSurface {
                    p: Vec3::new(r * c, y, -r * s),
                    n: Vec3::new(c, 0.0, -s),
                    uv: Vec2::new(u, y / self.height),
                    dpdu: Vec3::new(-s, 0.0, -c) * (self.phi_max * r),
                    dpdv: Vec3::new(0.0, self.height, 0.0),
                }
            }
        };
        s.p += self.base;
        s
    }

    /// Area of each part, side first (caps 0 when open).
    pub fn part_areas(&self) -> [f32; 3] {
        let r = self.radius;
        let cap = if self.open { 0.0 } else { PI * r * r };
        [self.phi_max * r * self.height, cap, cap]
    }

    /// A point of `part` uniform by area from `u`, with its outward normal.
    pub fn sample_part(&self, part: u32, u: Vec2) -> (Vec3, Vec3) {
        let (q, n) = match part {
            BASE => (cap_sample(u, 0.0, self.radius), -Vec3::Y),
            TOP => (cap_sample(u, self.height, self.radius), Vec3::Y),
            _ => {
                // phi_max / TAU is exactly 1 for a whole turn: the same draws as before.
                let c = circle(u.x * (self.phi_max / TAU));
                let n = Vec3::new(c.x, 0.0, -c.y);
                (n * self.radius + Vec3::new(0.0, u.y * self.height, 0.0), n)
            }
        };
        (q + self.base, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: Cylinder = Cylinder {
        base: Vec3::new(1.0, -1.0, 0.0),
        radius: 0.5,
        height: 2.0,
        open: false,
        phi_max: TAU,
    };

    #[test]
    fn side_and_caps_are_hit_where_expected() {
        let r = Ray::new(Vec3::new(-4.0, 0.0, 0.0), Vec3::X);
        let (t, part) = C.intersect(&r).unwrap();
        assert_eq!(part, SIDE);
        assert!((t - 4.5).abs() < 1e-6);
        let down = Ray::new(Vec3::new(1.2, 5.0, 0.1), -Vec3::Y);
        assert_eq!(C.intersect(&down), Some((4.0, TOP)));
        let up = Ray::new(Vec3::new(1.2, -5.0, 0.1), Vec3::Y);
        assert_eq!(C.intersect(&up), Some((4.0, BASE)));
        // Open: straight through the tube.
        let tube = Cylinder { open: true, ..C };
        assert_eq!(tube.intersect(&down), None);
        // From inside the tube: the far wall.
        let inside = Ray::new(Vec3::new(1.0, 0.0, 0.0), Vec3::Z);
        assert_eq!(tube.intersect(&inside).map(|h| h.1), Some(SIDE));
        // Above the top, beside the side: a miss.
        let over = Ray::new(Vec3::new(-4.0, 1.5, 0.0), Vec3::X);
        assert_eq!(C.intersect(&over), None);
        // Far away, the hit stays on the surface (no cancellation).
        let far = Ray::new(Vec3::new(1.1, 0.3, 1.0e4), -Vec3::Z);
        let (t, _) = C.intersect(&far).unwrap();
        let p = far.at(t) - C.base;
        assert!(((p.x * p.x + p.z * p.z).sqrt() - 0.5).abs() < 1e-3, "{p}");
    }

    #[test]
    fn normals_and_uvs_are_the_closed_forms() {
        for k in 0..64 {
            let phi = k as f32 * 0.37 - 3.0;
            let y = (k as f32 * 0.031) % 2.0;
            let p = C.base + Vec3::new(0.5 * phi.cos(), y, -0.5 * phi.sin());
            let s = C.surface(p, SIDE);
            let n = Vec3::new(phi.cos(), 0.0, -phi.sin());
            assert!((s.n - n).length() < 1e-5);
            assert!((s.p - p).length() < 1e-5);
            let u = (phi / TAU).rem_euclid(1.0);
            let du = (s.uv.x - u).abs();
            assert!(du.min(1.0 - du) < 1e-5, "{} {u}", s.uv.x);
            assert!((s.uv.y - y / 2.0).abs() < 1e-6);
            // dp/du x dp/dv points out, and dp/du is the derivative.
            assert!(s.dpdu.cross(s.dpdv).normalize().dot(n) > 0.9999);
            let eps = 1e-3;
            let p2 = C.base + Vec3::new(0.5 * (phi + eps).cos(), y, -0.5 * (phi + eps).sin());
            assert!(((p2 - p) / (eps / TAU) - s.dpdu).length() < 2e-3 * s.dpdu.length());
        }
        let top = C.surface(C.base + Vec3::new(0.25, 2.0, 0.0), TOP);
        assert_eq!(top.n, Vec3::Y);
        assert!((top.uv - Vec2::new(0.0, 0.5)).length() < 1e-6);
    }

    #[test]
    fn a_cut_tube_shows_its_inside_with_pbrts_uv() {
        // Half a turn: phi = atan2(-z, x) in [0, pi] keeps z <= 0.
        let half = Cylinder {
            base: Vec3::ZERO,
            radius: 1.0,
            height: 2.0,
            open: true,
            phi_max: PI,
        };
        let w = 0.75f32.sqrt();
        // From +z the near wall is cut away: the far wall, from inside.
        let r = Ray::new(Vec3::new(0.5, 1.0, 5.0), -Vec3::Z);
        let (t, part) = half.intersect(&r).unwrap();
        assert!((t - (5.0 + w)).abs() < 1e-5 && part == SIDE, "{t}");
        let s = half.surface(r.at(t), SIDE);
        assert!(s.n.dot(r.dir) > 0.0);
        // pbrt's u = phi / phi_max: phi = atan2(w, 0.5) = pi/3, so u = 1/3; v = y / height.
        assert!(
            (s.uv - Vec2::new(1.0 / 3.0, 0.5)).length() < 1e-5,
            "{:?}",
            s.uv
        );
        assert!(
            (s.dpdu - Vec3::new(-w, 0.0, -0.5) * PI).length() < 1e-5,
            "{}",
            s.dpdu
        );
        // From -z the outside of the kept wall.
        let back = Ray::new(Vec3::new(0.5, 1.0, -5.0), Vec3::Z);
        assert!((half.intersect(&back).unwrap().0 - (5.0 - w)).abs() < 1e-5);
        // Along x at z = 0.5 both walls are cut: a miss.
        assert_eq!(
            half.intersect(&Ray::new(Vec3::new(-5.0, 1.0, 0.5), Vec3::X)),
            None
        );
        // Area and samples: half the tube's, all on the kept half.
        assert!((half.part_areas()[0] - 2.0 * PI).abs() < 1e-5);
        for k in 0..100 {
            let (p, n) = half.sample_part(SIDE, Vec2::new(k as f32 / 100.0, 0.37));
            assert!(
                p.z <= 1e-6 && (n - Vec3::new(p.x, 0.0, p.z)).length() < 1e-5,
                "{p}"
            );
        }
    }
}
