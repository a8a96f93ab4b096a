//! Bounds of a set of emitters for the light BVH (pbrt-v4's `LightBounds`, after Conty and
//! Kulla 2018): a box around them, their total power, and a cone bounding the directions
//! they emit in (axis `w`, spread `theta_o` of the normals around it, `theta_e` of emission
//! around each normal); and the importance of such a set for a shading point.

use super::{Emitter, EmitterShape};
use crate::math::{Aabb, Vec3};
use std::f32::consts::{FRAC_PI_2, PI};

/// A set of emitters as the light BVH sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBounds {
    /// Box around the emitters.
    pub bounds: Aabb,
    /// Total power (luminance x area, the measure of the power selection).
    pub phi: f32,
    /// Axis of the cone of normals.
    pub w: Vec3,
    /// Cosine of the cone's half-angle `theta_o` (-1: every direction).
    pub cos_o: f32,
    /// Cosine of the spread `theta_e` of emission around each normal (pi / 2: one-sided
    /// surfaces that emit over their hemisphere, as every emitter here does).
    pub cos_e: f32,
}

/// Angle added to a merged cone of normals, so that rounding in the rotation of its axis
/// cannot leave a normal of the set just outside it (importance zero must mean that the
/// set sends nothing toward the point).
const CONE_MARGIN: f32 = 1e-4;

/// Power of an emitter: luminance x area (twice that for a two-sided one, which emits over
/// both hemispheres), as [`crate::scene::Scene::pick_emitter_by_power`] weighs it.
pub fn emitter_power(e: &Emitter) -> f64 {
    let sides = if e.two_sided { 2.0 } else { 1.0 };
    sides * luminance(e.radiance) * e.area as f64
}

/// The luminance of a linear sRGB colour (Rec. 709 weights), in f64: the measure of light
/// selection's powers.
#[inline]
pub(super) fn luminance(c: Vec3) -> f64 {
    let r = c.as_dvec3();
    0.2126 * r.x + 0.7152 * r.y + 0.0722 * r.z
}

impl LightBounds {
    /// The bounds of one emitter, with power `phi`.
    pub fn of_emitter(e: &Emitter, phi: f32) -> LightBounds {
        let cos_e = FRAC_PI_2.cos();
        match e.shape {
            EmitterShape::Parallelogram { .. } | EmitterShape::Triangle { .. } => {
                let (v, k) = e.vertices();
                LightBounds {
                    bounds: v[..k].iter().fold(Aabb::EMPTY, |b, p| b.grow(*p)),
                    phi,
                    w: e.normal,
                    // A two-sided emitter's normals are `normal` and its opposite: the cone
                    // of normals is the whole sphere.
                    cos_o: if e.two_sided { -1.0 } else { 1.0 },
                    cos_e,
                }
            }
            EmitterShape::Sphere(s) => LightBounds {
                bounds: s.bounds(),
                phi,
                w: Vec3::Z,
                cos_o: -1.0,
                cos_e,
            },
            EmitterShape::Primitive(p) => LightBounds {
                bounds: p.bounds(),
                phi,
                w: Vec3::Z,
                cos_o: -1.0,
                cos_e,
            },
            EmitterShape::Ellipsoid(el) => LightBounds {
                bounds: el.bounds(),
                phi,
                w: Vec3::Z,
                cos_o: -1.0,
                cos_e,
            },
        }
    }

    /// The bounds of both sets (pbrt-v4's `Union`).
    pub fn union(&self, o: &LightBounds) -> LightBounds {
        let (w, cos_o) = cone_union((self.w, self.cos_o), (o.w, o.cos_o));
        LightBounds {
            bounds: self.bounds.union(&o.bounds),
            phi: self.phi + o.phi,
            w,
            cos_o,
            cos_e: self.cos_e.min(o.cos_e),
        }
    }

    /// The box's centroid.
    pub fn centroid(&self) -> Vec3 {
        self.bounds.center()
    }

    /// An upper bound, up to a constant, of the light that the set sends to the point `p`
    /// with normal `n` (zero: no surface, no cosine), pbrt-v4's `LightBounds::Importance`:
    /// power / squared distance to the box's centre, times the cosine of the smallest angle
    /// between an emission direction of the set and the direction to `p`, times that of the
    /// smallest angle between `n` (either side) and a direction to the box. Zero only where
    /// no emitter of the set can light `p`. The squared distance is kept above half the
    /// diagonal's length, as pbrt-v4 keeps it (not a squared length, so the clamp depends
    /// on the scene's scale, but it stays below the bounding sphere's squared radius for
    /// boxes wider than 2 and so still tells near from far inside it; that radius as the
    /// clamp lost most of the tree's gain on `scenes/many_lights.test`), so points near or
    /// inside the set do not make it infinite.
    pub fn importance(&self, p: Vec3, n: Vec3) -> f32 {
        let pc = self.bounds.center();
        let diagonal = self.bounds.diagonal().length();
        let r2 = 0.25 * diagonal * diagonal;
        let dist2 = (p - pc).length_squared();
        let d2 = dist2.max(0.5 * diagonal).max(f32::MIN_POSITIVE);
        if dist2 <= r2 {
            // Inside the bounding sphere the box subtends every direction: both cosine
            // bounds are 1.
            return self.phi / d2;
        }
        let wi = (p - pc) * (1.0 / dist2.sqrt());
        let cos_w = self.w.dot(wi);
        let sin_w = safe_sqrt(1.0 - cos_w * cos_w);
        // The cone of directions from p to the bounding sphere, half-angle theta_b.
        let cos_b = safe_sqrt(1.0 - r2 / dist2);
        let sin_b = safe_sqrt(1.0 - cos_b * cos_b);
        // theta' = max(0, theta_w - theta_o - theta_b): the angle from the cone of normals
        // to the direction toward p, shrunk by the box's extent.
        let sin_o = safe_sqrt(1.0 - self.cos_o * self.cos_o);
        let cos_x = cos_sub_clamped((sin_w, cos_w), (sin_o, self.cos_o));
        let sin_x = sin_sub_clamped((sin_w, cos_w), (sin_o, self.cos_o));
        let cos_p = cos_sub_clamped((sin_x, cos_x), (sin_b, cos_b));
        if cos_p <= self.cos_e {
            return 0.0;
        }
        let mut importance = self.phi * cos_p / d2;
        if n != Vec3::ZERO {
            let cos_i = wi.dot(n).abs();
            let sin_i = safe_sqrt(1.0 - cos_i * cos_i);
            importance *= cos_sub_clamped((sin_i, cos_i), (sin_b, cos_b));
        }
        importance.max(0.0)
    }
}

#[inline]
fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

/// cos(max(0, a - b)) from the sines and cosines of angles a and b in [0, pi].
#[inline]
fn cos_sub_clamped((sin_a, cos_a): (f32, f32), (sin_b, cos_b): (f32, f32)) -> f32 {
    if cos_a > cos_b {
        1.0
    } else {
        cos_a * cos_b + sin_a * sin_b
    }
}

/// sin(max(0, a - b)) from the sines and cosines of angles a and b in [0, pi].
#[inline]
fn sin_sub_clamped((sin_a, cos_a): (f32, f32), (sin_b, cos_b): (f32, f32)) -> f32 {
    if cos_a > cos_b {
        0.0
    } else {
        sin_a * cos_b - cos_a * sin_b
    }
}

/// The angle between unit vectors, accurate near 0 and pi (pbrt-v4's `AngleBetween`).
fn angle_between(a: Vec3, b: Vec3) -> f32 {
    if a.dot(b) < 0.0 {
        PI - 2.0 * ((a + b).length() * 0.5).min(1.0).asin()
    } else {
        2.0 * ((b - a).length() * 0.5).min(1.0).asin()
    }
}

/// The smallest cone holding two cones (axis, cosine of the half-angle), pbrt-v4's
/// `Union(DirectionCone, DirectionCone)`, widened by [`CONE_MARGIN`] where it is new.
fn cone_union(a: (Vec3, f32), b: (Vec3, f32)) -> (Vec3, f32) {
    let theta_a = a.1.clamp(-1.0, 1.0).acos();
    let theta_b = b.1.clamp(-1.0, 1.0).acos();
    let theta_d = angle_between(a.0, b.0);
    if (theta_d + theta_b).min(PI) <= theta_a {
        return a;
    }
    if (theta_d + theta_a).min(PI) <= theta_b {
        return b;
    }
    let theta_o = 0.5 * (theta_a + theta_d + theta_b) + CONE_MARGIN;
    if theta_o >= PI {
        return (a.0, -1.0);
    }
    let axis = a.0.cross(b.0);
    if axis.length_squared() == 0.0 {
        return (a.0, -1.0);
    }
    // Rotate a's axis toward b's by theta_o - theta_a about their common normal (a.0 is
    // perpendicular to it, so Rodrigues' formula has no third term).
    let k = axis.normalize();
    let theta_r = theta_o - CONE_MARGIN - theta_a;
    let w = (a.0 * theta_r.cos() + k.cross(a.0) * theta_r.sin()).normalize();
    (w, theta_o.cos())
}

/// pbrt-v4's `EvaluateCost` of a split's side: power x the solid-angle measure of the
/// orientation cone x surface area, times the box's aspect along the split axis `dim`
/// of `parent` (long thin boxes are penalised for splits across their short sides).
pub fn split_cost(b: &LightBounds, parent: &Aabb, dim: usize) -> f32 {
    let theta_o = b.cos_o.clamp(-1.0, 1.0).acos();
    let theta_e = b.cos_e.clamp(-1.0, 1.0).acos();
    let theta_w = (theta_o + theta_e).min(PI);
    let sin_o = safe_sqrt(1.0 - b.cos_o * b.cos_o);
    let m_omega = 2.0 * PI * (1.0 - b.cos_o)
        + FRAC_PI_2
            * (2.0 * theta_w * sin_o - (theta_o - 2.0 * theta_w).cos() - 2.0 * theta_o * sin_o
                + b.cos_o);
    let d = parent.diagonal();
    let kr = d.max_element() / d[dim];
    b.phi * m_omega * kr * b.bounds.area()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    fn random_unit(rng: &mut Pcg32) -> Vec3 {
        loop {
            let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }

    #[test]
    fn merged_cones_hold_both_cones() {
        // Every direction within either cone is within their union (sampled at the rims,
        // where a cone too small would show first).
        let mut rng = Pcg32::new(3, 7);
        for _ in 0..2000 {
            let a = (random_unit(&mut rng), rng.next_f32() * 2.0 - 1.0);
            let b = (
                random_unit(&mut rng),
                if rng.next_f32() < 0.5 { 1.0 } else { 0.9 },
            );
            let (w, cos_u) = cone_union(a, b);
            for (axis, cos) in [a, b] {
                let (t, s) = crate::math::orthonormal_basis(axis);
                let sin = safe_sqrt(1.0 - cos * cos);
                for k in 0..8 {
                    let phi = k as f32 * PI / 4.0;
                    let d = (axis * cos + (t * phi.cos() + s * phi.sin()) * sin).normalize();
                    assert!(
                        angle_between(w, d) <= cos_u.clamp(-1.0, 1.0).acos() + 1e-5,
                        "{a:?} {b:?} -> {w:?} {cos_u}"
                    );
                }
            }
        }
    }

    #[test]
    fn importance_is_zero_only_where_the_emitter_sends_nothing() {
        // A triangle emitting toward +z: behind its plane and beyond the box's bounding
        // sphere (radius sqrt(2) / 2: the bound is loose, not wrong, inside it) importance
        // is zero; in front, facing it, it is positive.
        let e = Emitter::triangle([Vec3::ZERO, Vec3::X, Vec3::Y], Vec3::ONE);
        let b = LightBounds::of_emitter(&e, emitter_power(&e) as f32);
        assert!((b.w - Vec3::Z).length() < 1e-6);
        let mut rng = Pcg32::new(5, 1);
        for _ in 0..5000 {
            let p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 6.0 - 3.0;
            let n = random_unit(&mut rng);
            let i = b.importance(p, n);
            assert!(i.is_finite() && i >= 0.0);
            if p.z < -0.75 {
                assert_eq!(i, 0.0, "{p}");
            }
            // Points well in front, facing it, see it.
            if p.z > 1e-2 && n.dot(Vec3::new(0.3, 0.3, 0.0) - p) > 0.0 {
                assert!(i > 0.0, "{p} {n}");
            }
        }
        // At the centre of the box, and on the emitter: finite and positive.
        for p in [b.bounds.center(), Vec3::new(0.25, 0.25, 0.0)] {
            let i = b.importance(p, Vec3::Z);
            assert!(i.is_finite() && i > 0.0, "{p}: {i}");
        }
    }
}
