//! Area emitters for the Monte Carlo integrators: the course's one-sided parallelogram lights
//! and emissive triangles. Each can be sampled uniformly by area and intersected.

use crate::math::{Ray, Vec2, Vec3};

/// The shape of an emitter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EmitterShape {
    /// Corner `a` and edges `ab`, `ac` (the `quadLight` command).
    Parallelogram {
        /// Corner a.
        corner: Vec3,
        /// Edge a -> b.
        ab: Vec3,
        /// Edge a -> c.
        ac: Vec3,
    },
    /// A world-space triangle of an emissive material.
    Triangle {
        /// Vertices.
        p: [Vec3; 3],
    },
}

/// A one-sided area light with constant radiance, emitting on the side of `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emitter {
    /// Geometry.
    pub shape: EmitterShape,
    /// Unit normal of the emitting side.
    pub normal: Vec3,
    /// Area.
    pub area: f32,
    /// Emitted radiance.
    pub radiance: Vec3,
}

impl Emitter {
    /// The course's quad light: emits toward `ac x ab`.
    pub fn parallelogram(corner: Vec3, ab: Vec3, ac: Vec3, radiance: Vec3) -> Self {
        let n = ac.cross(ab);
        Emitter {
            shape: EmitterShape::Parallelogram { corner, ab, ac },
            normal: n.normalize(),
            area: n.length(),
            radiance,
        }
    }

    /// An emissive triangle: emits on its counter-clockwise (front) side.
    pub fn triangle(p: [Vec3; 3], radiance: Vec3) -> Self {
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        Emitter {
            shape: EmitterShape::Triangle { p },
            normal: n.normalize(),
            area: 0.5 * n.length(),
            radiance,
        }
    }

    /// A point uniformly distributed over the emitter, from `u` in [0, 1)^2.
    #[inline]
    pub fn sample(&self, u: Vec2) -> Vec3 {
        match self.shape {
            EmitterShape::Parallelogram { corner, ab, ac } => corner + ab * u.x + ac * u.y,
            EmitterShape::Triangle { p } => {
                // Square-root parametrisation (uniform over the triangle).
                let s = u.x.sqrt();
                p[0] * (1.0 - s) + p[1] * (s * (1.0 - u.y)) + p[2] * (s * u.y)
            }
        }
    }

    /// Radiance leaving the emitter toward direction `w` (pointing away from it).
    #[inline]
    pub fn radiance_toward(&self, w: Vec3) -> Vec3 {
        if w.dot(self.normal) > 0.0 {
            self.radiance
        } else {
            Vec3::ZERO
        }
    }

    /// The polygon's vertices in order (for Arvo's formula).
    pub fn vertices(&self) -> ([Vec3; 4], usize) {
        match self.shape {
            EmitterShape::Parallelogram { corner, ab, ac } => {
                ([corner, corner + ab, corner + ab + ac, corner + ac], 4)
            }
            EmitterShape::Triangle { p } => ([p[0], p[1], p[2], p[2]], 3),
        }
    }

    /// Ray parameter of a hit with the parallelogram (either side), for camera visibility.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        let EmitterShape::Parallelogram { corner, ab, ac } = self.shape else {
            return None;
        };
        let n = ab.cross(ac);
        let denom = n.dot(ray.dir);
        if denom == 0.0 {
            return None;
        }
        let t = n.dot(corner - ray.origin) / denom;
        if !(t > ray.t_min && t < ray.t_max) {
            return None;
        }
        let d = ray.at(t) - corner;
        // Coordinates along the (possibly non-orthogonal) edges.
        let (aa, bb, cc) = (ab.dot(ab), ab.dot(ac), ac.dot(ac));
        let (d1, d2) = (d.dot(ab), d.dot(ac));
        let det = aa * cc - bb * bb;
        let u = (cc * d1 - bb * d2) / det;
        let v = (aa * d2 - bb * d1) / det;
        ((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)).then_some(t)
    }
}

/// Irradiance at `p` with normal `n` from a polygon of constant unit radiance (Arvo 1995):
/// `E = 1/2 sum_k theta_k (Gamma_k . n)`, where `theta_k` is the angle the edge k subtends at
/// `p` and `Gamma_k` the unit normal of the plane through `p` and the edge. The sign is fixed
/// so that a polygon in front of the surface gives positive irradiance.
pub fn polygon_irradiance(verts: &[Vec3], p: Vec3, n: Vec3) -> f32 {
    let mut sum = 0.0;
    for k in 0..verts.len() {
        let a = (verts[k] - p).normalize();
        let b = (verts[(k + 1) % verts.len()] - p).normalize();
        let theta = a.dot(b).clamp(-1.0, 1.0).acos();
        let gamma = a.cross(b).normalize_or_zero();
        sum += theta * gamma.dot(n);
    }
    (0.5 * sum).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn irradiance_of_a_square_above_a_point_matches_the_closed_form() {
        // A unit-radiance square [-a, a]^2 at height h above p, facing down: E = 4 * the
        // corner-patch formula; for a -> infinity it tends to pi.
        let (a, h) = (1.0f32, 1.0f32);
        let e = Emitter::parallelogram(
            Vec3::new(-a, -a, h),
            Vec3::new(2.0 * a, 0.0, 0.0),
            Vec3::new(0.0, 2.0 * a, 0.0),
            Vec3::ONE,
        );
        let (v, k) = e.vertices();
        let got = polygon_irradiance(&v[..k], Vec3::ZERO, Vec3::Z);
        // A rectangle x by y with a corner straight above p at height h has the form factor
        // F = 1/(2 pi) (x/rx atan(y/rx) + y/ry atan(x/ry)), rx = sqrt(x^2 + h^2), and
        // E = pi L F; the square is four such rectangles.
        let f = |x: f32, y: f32| {
            let (rx, ry) = ((x * x + h * h).sqrt(), (y * y + h * h).sqrt());
            x / rx * (y / rx).atan() + y / ry * (x / ry).atan()
        };
        let want = 4.0 * std::f32::consts::PI * f(a, a) / (2.0 * std::f32::consts::PI);
        assert!((got - want).abs() < 1e-4, "{got} vs {want}");
        let big = Emitter::parallelogram(
            Vec3::new(-1e3, -1e3, 1.0),
            Vec3::new(2e3, 0.0, 0.0),
            Vec3::new(0.0, 2e3, 0.0),
            Vec3::ONE,
        );
        let (v, k) = big.vertices();
        assert!(
            (polygon_irradiance(&v[..k], Vec3::ZERO, Vec3::Z) - std::f32::consts::PI).abs() < 2e-2
        );
    }

    #[test]
    fn quad_light_emits_toward_ac_cross_ab_and_samples_inside() {
        // The course's ceiling light: ab along +z, ac along +x, so ac x ab = -y (down).
        let e = Emitter::parallelogram(
            Vec3::new(-0.25, 1.999, -0.25),
            Vec3::new(0.0, 0.0, 0.5),
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::ONE,
        );
        assert!((e.normal - -Vec3::Y).length() < 1e-6);
        assert!((e.area - 0.25).abs() < 1e-6);
        let p = e.sample(Vec2::new(0.5, 0.5));
        assert!((p - Vec3::new(0.0, 1.999, 0.0)).length() < 1e-6);
        let down = Ray::new(Vec3::new(0.1, 3.0, 0.1), -Vec3::Y);
        assert!((e.intersect(&down).unwrap() - 1.001).abs() < 1e-5);
        let miss = Ray::new(Vec3::new(0.3, 3.0, 0.1), -Vec3::Y);
        assert!(e.intersect(&miss).is_none());
        assert_eq!(e.radiance_toward(-Vec3::Y), Vec3::ONE);
        assert_eq!(e.radiance_toward(Vec3::Y), Vec3::ZERO);
    }

    #[test]
    fn triangle_samples_are_uniform() {
        let e = Emitter::triangle([Vec3::ZERO, Vec3::X, Vec3::Y], Vec3::ONE);
        let mut rng = crate::sampling::Pcg32::new(1, 1);
        let n = 40_000;
        let mut left = 0;
        for _ in 0..n {
            let p = e.sample(Vec2::new(rng.next_f32(), rng.next_f32()));
            assert!(p.x >= -1e-6 && p.y >= -1e-6 && p.x + p.y <= 1.0 + 1e-6);
            left += (p.x < 0.25) as u32;
        }
        // Area fraction with x < 1/4: 1 - (3/4)^2 = 7/16.
        assert!((left as f32 / n as f32 - 7.0 / 16.0).abs() < 0.01);
    }
}
