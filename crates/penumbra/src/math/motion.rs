//! Object motion for motion blur: an object's transform at shutter open and at shutter close,
//! interpolated in between as Shoemake and Duff propose (pbrt-v4 3.10): each matrix split by
//! polar decomposition into translation T, rotation R and stretch S; T and S are interpolated
//! linearly, R by quaternion slerp (the shorter arc, so a rotation of 180 degrees or more
//! between open and close is not representable: split such motion into steps).

use super::{Aabb, Transform};
use glam::{DMat3, DMat4, DQuat, DVec3, Vec3};

/// A matrix split into translation, rotation and stretch: `M = T R S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decomposed {
    /// Translation.
    pub t: DVec3,
    /// Rotation (unit quaternion).
    pub r: DQuat,
    /// Stretch (symmetric).
    pub s: DMat3,
}

impl Decomposed {
    fn new(m: DMat4) -> Option<Decomposed> {
        let t = m.w_axis.truncate();
        let a = DMat3::from_mat4(m);
        // Polar decomposition by averaging with the inverse transpose (converges
        // quadratically for non-singular matrices).
        let mut r = a;
        for _ in 0..100 {
            let next = (r + r.inverse().transpose()) * 0.5;
            let delta = (0..3)
                .map(|c| (next.col(c) - r.col(c)).abs().max_element())
                .fold(0.0, f64::max);
            r = next;
            if delta < 1e-14 {
                break;
            }
        }
        // A mirroring transform: keep R a proper rotation, the mirror goes into S.
        if r.determinant() < 0.0 {
            r = -r;
        }
        let s = r.transpose() * a;
        let q = DQuat::from_mat3(&r).normalize();
        (q.is_finite() && s.is_finite()).then_some(Decomposed { t, r: q, s })
    }

    fn lerp(&self, other: &Decomposed, f: f64) -> DMat4 {
        let t = self.t.lerp(other.t, f);
        let r = self.r.slerp(other.r, f);
        let s = self.s * (1.0 - f) + other.s * f;
        let linear = DMat3::from_quat(r) * s;
        DMat4::from_cols(
            linear.x_axis.extend(0.0),
            linear.y_axis.extend(0.0),
            linear.z_axis.extend(0.0),
            t.extend(1.0),
        )
    }
}

/// How an object moves over the shutter interval: its world-space displacement `D(time)`
/// from where it was built (at shutter open), `D(open) = I`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    open: Decomposed,
    close: Decomposed,
    /// Inverse of the open transform.
    open_inverse: DMat4,
    shutter: [f32; 2],
}

/// Time steps at which a moving object's bounds are taken.
const BOUND_STEPS: usize = 64;

impl Motion {
    /// The motion from transform `open` (at the shutter's opening) to `close` (at its
    /// closing); `None` when either cannot be decomposed (singular).
    pub fn new(open: DMat4, close: DMat4, shutter: [f32; 2]) -> Option<Motion> {
        let open_inverse = open.inverse();
        if !open_inverse.is_finite() {
            return None;
        }
        Some(Motion {
            open: Decomposed::new(open)?,
            close: Decomposed::new(close)?,
            open_inverse,
            shutter,
        })
    }

    /// Fraction of the way from open to close at `time` (clamped to the shutter interval).
    #[inline]
    fn fraction(&self, time: f32) -> f64 {
        let [open, close] = self.shutter;
        if close > open {
            (((time - open) / (close - open)).clamp(0.0, 1.0)) as f64
        } else {
            0.0
        }
    }

    /// The motion's parts, for a backend that interpolates them itself (the GPU's): the
    /// transforms at open and close decomposed, the inverse of the open transform and the
    /// shutter interval.
    pub fn parts(&self) -> (Decomposed, Decomposed, DMat4, [f32; 2]) {
        (self.open, self.close, self.open_inverse, self.shutter)
    }

    /// The object's transform at `time` (interpolated, in f64).
    pub fn matrix_at(&self, time: f32) -> DMat4 {
        self.open.lerp(&self.close, self.fraction(time))
    }

    /// The displacement from the object as built (at open) to where it is at `time`.
    #[inline]
    pub fn displacement_at(&self, time: f32) -> Transform {
        Transform::from_matrix(self.matrix_at(time) * self.open_inverse)
            .unwrap_or(Transform::IDENTITY)
    }

    /// Bounds of everything that `bounds` (at open) sweeps over the shutter interval: the box
    /// at 65 times, each grown by the largest distance a corner moves in one step (a corner's
    /// path between two samples stays within that distance of both).
    pub fn swept_bounds(&self, bounds: &Aabb) -> Aabb {
        let corners = |m: &DMat4| -> [DVec3; 8] {
            std::array::from_fn(|i| {
                m.transform_point3(DVec3::new(
                    if i & 1 == 0 {
                        bounds.min.x
                    } else {
                        bounds.max.x
                    } as f64,
                    if i & 2 == 0 {
                        bounds.min.y
                    } else {
                        bounds.max.y
                    } as f64,
                    if i & 4 == 0 {
                        bounds.min.z
                    } else {
                        bounds.max.z
                    } as f64,
                ))
            })
        };
        let at = |k: usize| {
            let f = k as f64 / BOUND_STEPS as f64;
            corners(&(self.open.lerp(&self.close, f) * self.open_inverse))
        };
        let mut out = Aabb::EMPTY;
        let mut prev = at(0);
        let mut step = 0.0f64;
        for k in 0..=BOUND_STEPS {
            let c = if k == 0 { prev } else { at(k) };
            for (a, b) in prev.iter().zip(&c) {
                step = step.max(a.distance(*b));
                out = out.grow(b.as_vec3());
            }
            prev = c;
        }
        let pad = Vec3::splat(step as f32) + out.min.abs().max(out.max.abs()) * 1e-6;
        Aabb {
            min: out.min - pad,
            max: out.max + pad,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::elementary::{rotate, scale, translate};

    fn close(a: DMat4, b: DMat4) -> bool {
        (0..4).all(|c| (a.col(c) - b.col(c)).abs().max_element() < 1e-9)
    }

    #[test]
    fn ends_are_exact_and_translation_is_linear() {
        let open =
            translate(1.0, 2.0, 3.0) * rotate(DVec3::Y, 30.0).unwrap() * scale(2.0, 1.0, 0.5);
        let close_m =
            translate(3.0, 2.0, 1.0) * rotate(DVec3::Y, 70.0).unwrap() * scale(1.0, 1.0, 1.5);
        let m = Motion::new(open, close_m, [0.0, 2.0]).unwrap();
        assert!(close(m.matrix_at(0.0), open));
        assert!(close(m.matrix_at(2.0), close_m));
        assert!(
            close(m.matrix_at(-1.0), open),
            "clamped before the shutter opens"
        );
        let mid = m.matrix_at(1.0);
        assert!((mid.w_axis.truncate() - DVec3::new(2.0, 2.0, 2.0)).length() < 1e-12);
        // Halfway: rotation by 50 degrees, stretch halfway between.
        let want =
            translate(2.0, 2.0, 2.0) * rotate(DVec3::Y, 50.0).unwrap() * scale(1.5, 1.0, 1.0);
        assert!(close(mid, want), "{mid:?}");
    }

    #[test]
    fn rotation_moves_points_along_the_arc() {
        // A point at distance 1 from the axis stays at distance 1 (slerp, not a matrix lerp).
        let m = Motion::new(
            DMat4::IDENTITY,
            rotate(DVec3::Z, 120.0).unwrap(),
            [0.0, 1.0],
        )
        .unwrap();
        for k in 0..=10 {
            let p = m.matrix_at(k as f32 / 10.0).transform_point3(DVec3::X);
            assert!((p.length() - 1.0).abs() < 1e-12);
            let angle = p.y.atan2(p.x).to_degrees();
            // Times are f32: the fraction is exact to about 1e-7.
            assert!((angle - 12.0 * k as f64).abs() < 1e-4, "{angle}");
        }
    }

    #[test]
    fn mirrored_transforms_decompose() {
        let open = scale(-1.0, 1.0, 1.0);
        let m = Motion::new(open, translate(0.0, 1.0, 0.0) * open, [0.0, 1.0]).unwrap();
        assert!(close(m.matrix_at(0.0), open));
        assert!(close(m.matrix_at(0.5), translate(0.0, 0.5, 0.0) * open));
    }

    #[test]
    fn swept_bounds_contain_the_object_at_all_times() {
        let m = Motion::new(
            DMat4::IDENTITY,
            translate(5.0, 0.0, 0.0) * rotate(DVec3::new(1.0, 1.0, 0.0), 150.0).unwrap(),
            [0.0, 1.0],
        )
        .unwrap();
        let b = Aabb {
            min: Vec3::new(-1.0, -0.5, -0.2),
            max: Vec3::new(1.0, 0.5, 0.2),
        };
        let swept = m.swept_bounds(&b);
        for k in 0..=1000 {
            let d = m.displacement_at(k as f32 / 1000.0);
            for i in 0..8 {
                let c = Vec3::new(
                    if i & 1 == 0 { b.min.x } else { b.max.x },
                    if i & 2 == 0 { b.min.y } else { b.max.y },
                    if i & 4 == 0 { b.min.z } else { b.max.z },
                );
                let p = d.point(c);
                assert!(
                    p.cmpge(swept.min).all() && p.cmple(swept.max).all(),
                    "{p} outside {swept:?}"
                );
            }
        }
    }
}
