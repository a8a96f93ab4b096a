//! Area emitters for the Monte Carlo integrators: the course's one-sided parallelogram lights,
//! emissive triangles and emissive spheres. Planar ones are sampled uniformly by area, spheres
//! uniformly over the cone of directions they subtend.

use crate::geometry::{Ellipsoid, Primitive, Sphere};
use crate::math::{orthonormal_basis, Ray, Vec2, Vec3};
use crate::sampling::warp::{circle, uniform_cone};
use std::f32::consts::{PI, TAU};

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
    /// A sphere of an emissive material, emitting outward everywhere.
    Sphere(Sphere),
    /// An emissive sphere under a non-uniform scale, emitting outward everywhere.
    Ellipsoid(Ellipsoid),
    /// An emissive cylinder, cone, box or disk under an affine transform, emitting outward
    /// (a disk toward its normal), sampled uniformly by object-space area.
    Primitive(Primitive),
}

/// A point chosen on an emitter as seen from a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmitterPoint {
    /// The point on the emitter.
    pub point: Vec3,
    /// The emitter's unit normal there (its front, the emitting side of a one-sided one).
    pub normal: Vec3,
    /// Density of the direction toward `point`, per unit solid angle at the shading point;
    /// 0 when the point faces away.
    pub pdf: f32,
}

/// An area light: planar ones emit on the side of `normal`, spheres outward, and a
/// two-sided one ([`Emitter::two_sided`]) on both sides alike. Its radiance is constant,
/// or where an emission map drives it ([`Emitter::texture`]) the map's value at each point,
/// `radiance` then being the map's mean over the emitter (its power).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Emitter {
    /// Geometry.
    pub shape: EmitterShape,
    /// Unit normal of the emitting side (planar emitters; zero for spheres).
    pub normal: Vec3,
    /// Area.
    pub area: f32,
    /// Emitted radiance; for a textured emitter its mean, which sets its power.
    pub radiance: Vec3,
    /// Index of its emission map in [`crate::scene::Scene::emission_maps`], or
    /// [`Emitter::UNTEXTURED`].
    pub texture: u32,
    /// Emits the same radiance from its back (a sphere: into its inside) as from its front,
    /// as pbrt-v4's `twosided` area lights do; its power is then twice a one-sided one's.
    pub two_sided: bool,
}

impl Emitter {
    /// [`Emitter::texture`] of an emitter of constant radiance.
    pub const UNTEXTURED: u32 = u32::MAX;

    /// Whether an emission map gives its radiance point by point.
    #[inline]
    pub fn is_textured(&self) -> bool {
        self.texture != Emitter::UNTEXTURED
    }

    /// Whether a point with normal `n` emits toward `w` (pointing away).
    #[inline]
    pub fn faces(n: Vec3, w: Vec3) -> bool {
        w.dot(n) > 0.0
    }

    /// Whether this emitter's point with normal `n` emits toward `w` (pointing away): on
    /// its front, or on either side where it is two-sided.
    #[inline]
    pub fn emits_toward(&self, n: Vec3, w: Vec3) -> bool {
        self.two_sided || Emitter::faces(n, w)
    }

    /// The same emitter, emitting from both sides if `two_sided`.
    pub fn with_sides(self, two_sided: bool) -> Self {
        Emitter { two_sided, ..self }
    }

    /// The course's quad light: emits toward `ac x ab`.
    pub fn parallelogram(corner: Vec3, ab: Vec3, ac: Vec3, radiance: Vec3) -> Self {
        let n = ac.cross(ab);
        Emitter {
            shape: EmitterShape::Parallelogram { corner, ab, ac },
            normal: n.normalize(),
            area: n.length(),
            radiance,
            texture: Emitter::UNTEXTURED,
            two_sided: false,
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
            texture: Emitter::UNTEXTURED,
            two_sided: false,
        }
    }

    /// An emissive sphere.
    pub fn sphere(sphere: Sphere, radiance: Vec3) -> Self {
        Emitter {
            shape: EmitterShape::Sphere(sphere),
            normal: Vec3::ZERO,
            area: 4.0 * PI * sphere.radius * sphere.radius,
            radiance,
            texture: Emitter::UNTEXTURED,
            two_sided: false,
        }
    }

    /// An emissive ellipsoid. Its area (for choosing among lights only) is estimated by
    /// quadrature of the area scale factor over the object-space sphere.
    pub fn ellipsoid(e: Ellipsoid, radiance: Vec3) -> Self {
        let mut em = Emitter {
            shape: EmitterShape::Ellipsoid(e),
            normal: Vec3::ZERO,
            area: 1.0,
            radiance,
            texture: Emitter::UNTEXTURED,
            two_sided: false,
        };
        let n = 64;
        let mut inverse_density = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let (_, normal) = em.sample_area(u);
                inverse_density += em.inverse_area_density(normal) as f64;
            }
        }
        em.area = (inverse_density / (n * n) as f64) as f32;
        em
    }

    /// An emissive cylinder, cone, box or disk: its area exact under a similarity, else by
    /// quadrature ([`Primitive::area`]).
    pub fn primitive(p: Primitive, radiance: Vec3) -> Self {
        Emitter {
            shape: EmitterShape::Primitive(p),
            normal: Vec3::ZERO,
            area: p.area(),
            radiance,
            texture: Emitter::UNTEXTURED,
            two_sided: false,
        }
    }

    /// Inverse of the density per unit area of [`Emitter::sample_area`] at a point with
    /// normal `n` (the area, for all but ellipsoids).
    #[inline]
    fn inverse_area_density(&self, n: Vec3) -> f32 {
        match self.shape {
            EmitterShape::Ellipsoid(e) => {
                // dA_world = |det M| |M^-T n_o| dA_object, and |M^-T n_o| = 1 / |M^T n|.
                let m = crate::math::Mat3::from_mat4(e.to_world.matrix());
                let r = e.sphere.radius;
                4.0 * PI * r * r * m.determinant().abs() / (m.transpose() * n).length()
            }
            EmitterShape::Primitive(p) => p.inverse_area_density(n),
            _ => self.area,
        }
    }

    /// A point uniformly distributed over the emitter (planar ones, spheres) or over the
    /// object-space sphere (ellipsoids), from `u` in [0, 1)^2, with the normal there.
    /// Planar emitters inline, curved ones out of line: called out of line, the planar
    /// answer went through memory and its loads stalled on store forwarding (perf).
    #[inline(always)]
    fn sample_area(&self, u: Vec2) -> (Vec3, Vec3) {
        match self.shape {
            EmitterShape::Parallelogram { corner, ab, ac } => {
                (corner + ab * u.x + ac * u.y, self.normal)
            }
            EmitterShape::Triangle { p } => {
                // Square-root parametrisation (uniform over the triangle).
                let s = u.x.sqrt();
                (
                    p[0] * (1.0 - s) + p[1] * (s * (1.0 - u.y)) + p[2] * (s * u.y),
                    self.normal,
                )
            }
            _ => self.sample_curved_area(u),
        }
    }

    /// [`Emitter::sample_area`] for spheres and ellipsoids.
    #[inline(never)]
    fn sample_curved_area(&self, u: Vec2) -> (Vec3, Vec3) {
        match self.shape {
            EmitterShape::Sphere(s) => {
                let n = uniform_sphere(u);
                (s.center + n * s.radius, n)
            }
            EmitterShape::Ellipsoid(e) => {
                let n = uniform_sphere(u);
                let q = e.to_world.point(e.sphere.center + n * e.sphere.radius);
                (q, e.to_world.normal(n).normalize())
            }
            EmitterShape::Primitive(p) => p.sample_area(u),
            EmitterShape::Parallelogram { .. } | EmitterShape::Triangle { .. } => {
                unreachable!("planar emitters are sampled inline")
            }
        }
    }

    /// Density per solid angle at `p` of choosing, by area, the point `q` with normal `n`;
    /// zero where `q` faces away from `p`, unless the emitter is two-sided.
    /// Lane twin (one-sided planar emitters): `area_pdf` in `integrator/path/lanes/vertex.rs`.
    #[inline]
    fn area_pdf(&self, p: Vec3, q: Vec3, n: Vec3) -> f32 {
        // d^2 / (cos A) with cos = -to.n / d: one division.
        let to = q - p;
        let d2 = to.length_squared();
        let facing = -to.dot(n);
        let dot = if self.two_sided { facing.abs() } else { facing };
        if dot > 0.0 && d2 > 0.0 {
            d2 * d2.sqrt() / (dot * self.inverse_area_density(n))
        } else {
            0.0
        }
    }

    /// For a sphere seen from `p` outside it: sin^2 and 1 - cos of the cone's half-angle.
    #[inline]
    fn cone(s: &Sphere, p: Vec3) -> Option<(f32, f32)> {
        let d2 = (s.center - p).length_squared();
        let r2 = s.radius * s.radius;
        if d2 <= r2 * 1.0001 {
            return None;
        }
        let sin2 = r2 / d2;
        // 1 - cos computed without cancellation for small cones.
        let one_minus_cos = sin2 / (1.0 + (1.0 - sin2).sqrt());
        Some((sin2, one_minus_cos))
    }

    /// Chooses a point of the emitter to light `p`, from `u` in [0, 1)^2: planar emitters by
    /// area, spheres by direction within the cone they subtend (by area from inside).
    #[inline]
    pub fn sample_from(&self, p: Vec3, u: Vec2) -> EmitterPoint {
        if let EmitterShape::Sphere(s) = self.shape {
            if let Some((sin2_max, one_minus_cos_max)) = Self::cone(&s, p) {
                // pbrt-v4's sphere sampling: a direction in the cone, then the point it
                // meets, found by geometry rather than by a ray (no misses at the rim).
                let local = uniform_cone(u, 1.0 - one_minus_cos_max);
                let (cos_t, sin2_t) = if sin2_max < 0.000_685 {
                    let sin2 = sin2_max * u.x;
                    ((1.0 - sin2).sqrt(), sin2)
                } else {
                    (local.z, 1.0 - local.z * local.z)
                };
                let sin_max = sin2_max.sqrt();
                let cos_alpha =
                    sin2_t / sin_max + cos_t * (1.0 - sin2_t / sin2_max).max(0.0).sqrt();
                let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
                let phi = circle(u.y);
                let wc = (s.center - p).normalize();
                let (t, b) = orthonormal_basis(wc);
                let n = -(t * (sin_alpha * phi.x) + b * (sin_alpha * phi.y) + wc * cos_alpha);
                return EmitterPoint {
                    point: s.center + n * s.radius,
                    normal: n,
                    pdf: 1.0 / (TAU * one_minus_cos_max),
                };
            }
        }
        let (q, n) = self.sample_area(u);
        EmitterPoint {
            point: q,
            normal: n,
            pdf: self.area_pdf(p, q, n),
        }
    }

    /// Density per solid angle of [`Emitter::sample_from`] at `p` choosing the point `q` (with
    /// normal `n`) that the unit direction `wi` from `p` meets first.
    #[inline]
    pub fn pdf_from(&self, p: Vec3, q: Vec3, n: Vec3) -> f32 {
        if let EmitterShape::Sphere(s) = self.shape {
            if let Some((_, one_minus_cos_max)) = Self::cone(&s, p) {
                return 1.0 / (TAU * one_minus_cos_max);
            }
        }
        self.area_pdf(p, q, n)
    }

    /// Radiance leaving a point of the emitter with normal `n` toward `w` (pointing away).
    #[inline]
    pub fn radiance_toward(&self, n: Vec3, w: Vec3) -> Vec3 {
        if self.emits_toward(n, w) {
            self.radiance
        } else {
            Vec3::ZERO
        }
    }

    /// The polygon's vertices in order (for Arvo's formula); none for spheres.
    pub fn vertices(&self) -> ([Vec3; 4], usize) {
        match self.shape {
            EmitterShape::Parallelogram { corner, ab, ac } => {
                ([corner, corner + ab, corner + ab + ac, corner + ac], 4)
            }
            EmitterShape::Triangle { p } => ([p[0], p[1], p[2], p[2]], 3),
            EmitterShape::Sphere(_) | EmitterShape::Ellipsoid(_) | EmitterShape::Primitive(_) => {
                ([Vec3::ZERO; 4], 0)
            }
        }
    }

    /// Ray parameter of a hit with the parallelogram (either side), for camera visibility.
    /// Lane twin: `LaneShape::Parallelogram` in `scene/batch_lanes.rs`.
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

/// Uniform on the unit sphere.
#[inline]
fn uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let c = circle(u.y);
    Vec3::new(r * c.x, r * c.y, z)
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

/// Irradiance at `p` with normal `n` from a sphere of constant unit radiance, clipped by the
/// horizon of `n` where it straddles it (Snyder 1996, in the form of Lagarde and de Rousiers
/// 2014): `pi sin^2(sigma) cos(theta)` when fully above, sigma the cone's half-angle and theta
/// the angle from `n` to the centre.
pub fn sphere_irradiance(s: &Sphere, p: Vec3, n: Vec3) -> f32 {
    let to = s.center - p;
    let d2 = to.length_squared();
    if d2 <= s.radius * s.radius {
        // Inside the sphere: it fills the hemisphere.
        return PI;
    }
    let sin2_sigma = s.radius * s.radius / d2;
    let cos_t = (n.dot(to) / d2.sqrt()).clamp(-1.0, 1.0);
    if cos_t * cos_t > sin2_sigma {
        return PI * sin2_sigma * cos_t.max(0.0);
    }
    let sin_t = (1.0 - cos_t * cos_t).sqrt();
    let x = (1.0 / sin2_sigma - 1.0).sqrt();
    let y = -x * cos_t / sin_t;
    let sin_t_sqrt_y = sin_t * (1.0 - y * y).max(0.0).sqrt();
    ((cos_t * y.clamp(-1.0, 1.0).acos() - x * sin_t_sqrt_y) * sin2_sigma
        + (sin_t_sqrt_y / x).atan())
    .max(0.0)
}

#[cfg(test)]
mod tests;
