use crate::math::{Aabb, Ray, Transform, Vec3};

/// A sphere in world space: what a course `sphere` becomes under a similarity transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (> 0).
    pub radius: f32,
}

/// Roots of |o + t d - c|^2 = r^2 in ascending order, computed without the cancellation of the
/// textbook formula (Haines et al., Ray Tracing Gems, ch. 7).
#[inline]
fn sphere_roots(origin: Vec3, dir: Vec3, center: Vec3, radius: f32) -> Option<(f32, f32)> {
    let f = origin - center;
    let a = dir.length_squared();
    let b = -f.dot(dir);
    // Vector from the centre to the closest point of the line: exact even far from the sphere.
    let l = f + dir * (b / a);
    let disc = a * (radius * radius - l.length_squared());
    if disc < 0.0 {
        return None;
    }
    let c = f.length_squared() - radius * radius;
    let q = b + disc.sqrt().copysign(b);
    if q == 0.0 {
        // Ray origin at the centre with... only possible when c == 0 and b == 0.
        return Some((0.0, 0.0));
    }
    let (t0, t1) = (c / q, q / a);
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// The smaller root inside `(t_min, t_max)`.
#[inline]
fn nearest_root(roots: (f32, f32), ray: &Ray) -> Option<f32> {
    let (t0, t1) = roots;
    if t0 > ray.t_min && t0 < ray.t_max {
        Some(t0)
    } else if t1 > ray.t_min && t1 < ray.t_max {
        Some(t1)
    } else {
        None
    }
}

impl Sphere {
    /// Nearest ray parameter of a hit inside the ray's range. Lane twin: `LaneShape::Sphere`
    /// in `scene/batch_lanes.rs`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        nearest_root(
            sphere_roots(ray.origin, ray.dir, self.center, self.radius)?,
            ray,
        )
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        let r = Vec3::splat(self.radius);
        Aabb::from_points(self.center - r, self.center + r)
    }

    /// Surface point (reprojected onto the sphere to cancel the error of `o + t d`) and unit
    /// outward normal of the hit at `t`.
    #[inline]
    pub fn surface(&self, ray: &Ray, t: f32) -> (Vec3, Vec3) {
        let d = ray.at(t) - self.center;
        let n = d.normalize();
        (self.center + n * self.radius, n)
    }
}

/// A sphere under an arbitrary affine transform: the ray is taken to object space, where the
/// sphere is intersected, and results are brought back (normals by the inverse transpose).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    /// The sphere in object space.
    pub sphere: Sphere,
    /// Object to world.
    pub to_world: Transform,
}

impl Ellipsoid {
    #[inline]
    fn object_ray(&self, ray: &Ray) -> Ray {
        Ray {
            origin: self.to_world.inv_point(ray.origin),
            // Not renormalised: t keeps its meaning in world units.
            dir: self.to_world.inv_vector(ray.dir),
            t_min: ray.t_min,
            t_max: ray.t_max,
            time: ray.time,
        }
    }

    /// Nearest ray parameter of a hit inside the ray's range.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        self.sphere.intersect(&self.object_ray(ray))
    }

    /// Exact bounding box of the transformed sphere.
    pub fn bounds(&self) -> Aabb {
        let c = self.to_world.point(self.sphere.center);
        let e = self.to_world.ball_half_extent() * self.sphere.radius;
        Aabb::from_points(c - e, c + e)
    }

    /// World-space surface point and unit normal of the hit at `t`.
    #[inline]
    pub fn surface(&self, ray: &Ray, t: f32) -> (Vec3, Vec3) {
        let (p_obj, n_obj) = self.sphere.surface(&self.object_ray(ray), t);
        (
            self.to_world.point(p_obj),
            self.to_world.normal(n_obj).normalize(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::elementary::{rotate, scale, translate};
    use glam::DVec3;

    const UNIT: Sphere = Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    };

    #[test]
    fn hit_from_outside_returns_near_root() {
        let r = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -1.0));
        assert!((UNIT.intersect(&r).unwrap() - 4.0).abs() < 1e-6);
        // Unnormalised direction: t in units of dir.
        let r2 = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -2.0));
        assert!((UNIT.intersect(&r2).unwrap() - 2.0).abs() < 1e-6);
    }

    #[test]
    fn miss_and_behind() {
        let miss = Ray::new(Vec3::new(0.0, 1.01, 5.0), Vec3::new(0.0, 0.0, -1.0));
        assert!(UNIT.intersect(&miss).is_none());
        let behind = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, 1.0));
        assert!(UNIT.intersect(&behind).is_none());
    }

    #[test]
    fn inside_returns_far_root() {
        let r = Ray::new(Vec3::new(0.0, 0.0, 0.5), Vec3::new(0.0, 0.0, -1.0));
        assert!((UNIT.intersect(&r).unwrap() - 1.5).abs() < 1e-6);
    }

    #[test]
    fn grazing_ray_touches_once() {
        let graze = Ray::new(Vec3::new(-5.0, 1.0, 0.0), Vec3::X);
        let t = UNIT.intersect(&graze).expect("tangent ray hits");
        assert!((t - 5.0).abs() < 1e-2);
        let (p, n) = UNIT.surface(&graze, t);
        assert!((p - Vec3::Y).length() < 1e-2 && n.y > 0.99);
    }

    #[test]
    fn distant_ray_is_precise() {
        // 1e4 units away the textbook formula loses most digits; the point must stay on the
        // sphere to f32 precision.
        let r = Ray::new(Vec3::new(0.3, 0.2, 1.0e4), Vec3::new(0.0, 0.0, -1.0));
        let t = UNIT.intersect(&r).unwrap();
        let expect = 1.0e4 - (1.0f32 - 0.13).sqrt();
        assert!((t - expect).abs() < 2e-3, "{t} vs {expect}");
        let (p, _) = UNIT.surface(&r, t);
        assert!((p.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn range_limits_are_respected() {
        let r = Ray {
            t_max: 3.9,
            ..Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z)
        };
        assert!(UNIT.intersect(&r).is_none());
    }

    fn ellipsoid(m: glam::DMat4) -> Ellipsoid {
        Ellipsoid {
            sphere: UNIT,
            to_world: Transform::from_matrix(m).unwrap(),
        }
    }

    #[test]
    fn ellipsoid_hit_and_normal_by_inverse_transpose() {
        // x^2/4 + y^2 + z^2 = 1.
        let e = ellipsoid(scale(2.0, 1.0, 1.0));
        let r = Ray::new(Vec3::new(10.0, 0.0, 0.0), -Vec3::X);
        let t = e.intersect(&r).unwrap();
        assert!((t - 8.0).abs() < 1e-5);
        // At (sqrt2, sqrt(1/2), 0) the gradient of x^2/4 + y^2 is (x/2, 2y) = (0.7071, 1.4142).
        let p0 = Vec3::new(2f32.sqrt(), 0.5f32.sqrt(), 0.0);
        let expect = Vec3::new(p0.x / 2.0, 2.0 * p0.y, 0.0).normalize();
        // Come in along the true normal: the first hit is p0 itself.
        let r2 = Ray::new(p0 + expect * 5.0, -expect);
        let t2 = e.intersect(&r2).unwrap();
        let (p, n) = e.surface(&r2, t2);
        assert!((p - p0).length() < 1e-4, "{p} vs {p0}");
        assert!((n - expect).length() < 1e-4, "{n} vs {expect}");
        // The forward-transformed object normal M * (p0 / (2,1,1)) = p0 would be wrong.
        let naive = p0.normalize();
        assert!((naive - expect).length() > 0.1);
    }

    #[test]
    fn ellipsoid_bounds_are_tight() {
        let e = ellipsoid(
            translate(1.0, 2.0, 3.0) * rotate(DVec3::Z, 45.0).unwrap() * scale(1.0, 0.25, 0.25),
        );
        let b = e.bounds();
        // Sample the surface: every point inside, and extremes reach the box within 1%.
        let mut hi = Vec3::NEG_INFINITY;
        for i in 0..200 {
            for j in 0..100 {
                let (th, ph) = (i as f32 * 0.0314159, j as f32 * 0.0314159);
                let p = Vec3::new(ph.sin() * th.cos(), ph.sin() * th.sin(), ph.cos());
                let w = e.to_world.point(p);
                assert!(w.cmpge(b.min - 1e-4).all() && w.cmple(b.max + 1e-4).all());
                hi = hi.max(w);
            }
        }
        assert!(((hi - b.max) / b.diagonal()).abs().max_element() < 0.01);
    }
}
