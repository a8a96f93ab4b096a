//! Splitting planes and the conservative side test that files primitives under them.
//!
//! A plane is stored in f32 exactly as traversal reads it; everything the build derives from
//! it is computed in f64, where the products of f32 values are exact, with an explicit
//! rounding bound. So "this primitive lies wholly behind the plane" is never claimed unless
//! it is true of the stored plane in exact arithmetic.

use crate::math::{Aabb, Vec3};
use glam::DVec3;

/// Relative rounding bound of `n . v - d` in f64 (three exact products, three additions:
/// at most 3 ulps of the magnitudes summed), with a factor of five to spare.
const SIDE_TOL: f64 = 16.0 * f64::EPSILON;

/// The plane `n . p = d`, `n` of unit length (to f32 precision). `n . p - d` is the signed
/// distance: negative behind ("back"), positive in front.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Plane {
    pub n: Vec3,
    pub d: f32,
}

/// Normals tried through the centre of a primitive known only by its bounds: the three axes
/// and the four body diagonals (cube corners), unnormalised.
const ORIENTATIONS: [[f64; 3]; 7] = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, 1.0],
];

/// How many fallback orientations there are.
pub(super) const FALLBACKS: usize = ORIENTATIONS.len();

impl Plane {
    /// The plane with normal `n` (any length) through `p`, or `None` when it does not fit in
    /// f32 (a degenerate normal, coordinates near f32's range).
    pub fn through(n: DVec3, p: DVec3) -> Option<Plane> {
        let len = n.length();
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let n = (n / len).as_vec3();
        // The offset is taken from the stored (rounded) normal, so that `p` lies on the
        // stored plane up to one rounding of `d`.
        let d = n.as_dvec3().dot(p) as f32;
        (n.is_finite() && n != Vec3::ZERO && d.is_finite()).then_some(Plane { n, d })
    }

    /// The plane of a triangle, `None` when it is degenerate.
    pub fn of_triangle(t: &[Vec3; 3]) -> Option<Plane> {
        let [a, b, c] = t.map(|v| v.as_dvec3());
        Plane::through((b - a).cross(c - a), (a + b + c) / 3.0)
    }

    /// The plane through the centre of `b` with fallback orientation `k % FALLBACKS`.
    pub fn through_centre(b: &Aabb, k: usize) -> Option<Plane> {
        let c = (b.min.as_dvec3() + b.max.as_dvec3()) * 0.5;
        Plane::through(DVec3::from_array(ORIENTATIONS[k % FALLBACKS]), c)
    }

    /// The plane perpendicular to `axis` at `pos`.
    pub fn axis(axis: usize, pos: f32) -> Option<Plane> {
        let mut n = Vec3::ZERO;
        n[axis] = 1.0;
        pos.is_finite().then_some(Plane { n, d: pos })
    }

    /// Signed distance of `v` and its rounding bound, in f64.
    #[inline]
    fn distance(&self, v: Vec3) -> (f64, f64) {
        let (n, v) = (self.n.as_dvec3(), v.as_dvec3());
        let d = self.d as f64;
        let s = n.dot(v) - d;
        (s, SIDE_TOL * (n.abs().dot(v.abs()) + d.abs()))
    }

    /// Which sides the convex hull of `points` reaches, as (back, front); a point in the
    /// plane (within rounding) counts for both. True means "may reach": a false is certain.
    #[inline]
    pub fn sides_of_points(&self, points: &[Vec3]) -> (bool, bool) {
        let (mut back, mut front) = (false, false);
        for &v in points {
            let (s, e) = self.distance(v);
            back |= s <= e;
            front |= s >= -e;
        }
        (back, front)
    }

    /// [`Plane::sides_of_points`] for a box: only the corners nearest and farthest along the
    /// normal matter.
    #[inline]
    pub fn sides_of_box(&self, b: &Aabb) -> (bool, bool) {
        let pick = |toward: bool| {
            Vec3::from_array([0, 1, 2].map(|a| {
                if (self.n[a] >= 0.0) == toward {
                    b.max[a]
                } else {
                    b.min[a]
                }
            }))
        };
        let (s_lo, e_lo) = self.distance(pick(false));
        let (s_hi, e_hi) = self.distance(pick(true));
        (s_lo <= e_lo, s_hi >= -e_hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangle_lies_in_its_own_plane_on_both_sides() {
        let t = [
            Vec3::new(0.1, 0.2, 0.3),
            Vec3::new(1.7, -0.4, 0.9),
            Vec3::new(-0.3, 2.2, 1.1),
        ];
        let p = Plane::of_triangle(&t).unwrap();
        assert!((p.n.length() - 1.0).abs() < 1e-6);
        assert_eq!(p.sides_of_points(&t), (true, true));
        // Moved off along the normal: one side only.
        let off = t.map(|v| v + p.n * 1e-3);
        assert_eq!(p.sides_of_points(&off), (false, true));
        let back = t.map(|v| v - p.n * 1e-3);
        assert_eq!(p.sides_of_points(&back), (true, false));
    }

    #[test]
    fn the_box_test_agrees_with_all_eight_corners() {
        let mut rng = crate::sampling::Pcg32::new(3, 3);
        let mut r = || rng.next_f32() * 2.0 - 1.0;
        for _ in 0..500 {
            let a = Vec3::new(r(), r(), r());
            let b = Aabb::from_points(a, a + Vec3::new(r(), r(), r()) * 0.3);
            let Some(p) = Plane::through_centre(
                &Aabb::from_points(a * 0.5, a * 0.5),
                3 + (r() > 0.0) as usize,
            ) else {
                continue;
            };
            let corners: Vec<Vec3> = (0..8)
                .map(|i| {
                    Vec3::new(
                        if i & 1 == 0 { b.min.x } else { b.max.x },
                        if i & 2 == 0 { b.min.y } else { b.max.y },
                        if i & 4 == 0 { b.min.z } else { b.max.z },
                    )
                })
                .collect();
            assert_eq!(p.sides_of_box(&b), p.sides_of_points(&corners));
        }
    }

    #[test]
    fn planes_that_do_not_fit_f32_are_refused() {
        let huge = [
            Vec3::splat(3e38),
            Vec3::new(3e38, -3e38, 3e38),
            Vec3::splat(-3e38),
        ];
        assert!(Plane::of_triangle(&[Vec3::ZERO, Vec3::X, Vec3::X * 2.0]).is_none());
        if let Some(p) = Plane::of_triangle(&huge) {
            assert!(p.d.is_finite() && p.n.is_finite());
        }
        assert!(Plane::axis(0, f32::INFINITY).is_none());
    }
}
