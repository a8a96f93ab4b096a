//! The mapping between map directions and image points, Mitsuba 3's (see the parent
//! module's documentation for the conventions), in arithmetic of our own so that it gives
//! the same answer on every platform.

use crate::math::{Vec2, Vec3};
use crate::sampling::distribution::ONE_MINUS_EPSILON;
use crate::sampling::warp::circle;
use std::f32::consts::FRAC_1_PI;

/// `atan2(y, x) / (2 pi)`, in turns from -1/2 to 1/2. Own arithmetic rather than the
/// platform's `atan2f` (not correctly rounded, so free to differ between libms), for the same
/// reason as [`circle`]: the same image everywhere. The ratio of the smaller to the larger
/// magnitude is reduced to within tan(pi/8) of 0 (by atan t = pi/4 + atan((t - 1)/(t + 1))),
/// where the Taylor series to degree 15 is within 2e-8; within 1.5e-7 turns in f32 (tested).
#[inline]
fn atan2_turns(y: f32, x: f32) -> f32 {
    const TAN_PI_8: f32 = 0.414_213_57;
    const INV_TAU: f32 = 0.5 * FRAC_1_PI;
    let (ax, ay) = (x.abs(), y.abs());
    let (small, large) = if ay > ax { (ax, ay) } else { (ay, ax) };
    if large == 0.0 {
        return 0.0;
    }
    let t = small / large;
    let (r, base) = if t > TAN_PI_8 {
        ((t - 1.0) / (t + 1.0), 0.125)
    } else {
        (t, 0.0)
    };
    let r2 = r * r;
    let series = 1.0
        + r2 * (-1.0 / 3.0
            + r2 * (1.0 / 5.0
                + r2 * (-1.0 / 7.0
                    + r2 * (1.0 / 9.0
                        + r2 * (-1.0 / 11.0 + r2 * (1.0 / 13.0 + r2 * (-1.0 / 15.0)))))));
    let mut turns = base + r * series * INV_TAU;
    if ay > ax {
        turns = 0.25 - turns;
    }
    if x < 0.0 {
        turns = 0.5 - turns;
    }
    if y < 0.0 {
        -turns
    } else {
        turns
    }
}

/// The image point `(u in [0, 1), v in [0, 1])` of map direction `d` (any length), with
/// sin(theta) of its unit direction (0 for a zero direction).
#[inline]
pub(super) fn direction_to_uv(d: Vec3) -> (Vec2, f32) {
    let rho = (d.x * d.x + d.z * d.z).sqrt();
    let len = (rho * rho + d.y * d.y).sqrt();
    let u = atan2_turns(d.x, -d.z);
    let u = if u < 0.0 { u + 1.0 } else { u };
    // The angle from +Y is in [0, pi]: half a turn at most.
    let v = 2.0 * atan2_turns(rho, d.y);
    let sin_theta = if len > 0.0 { rho / len } else { 0.0 };
    (Vec2::new(u.min(ONE_MINUS_EPSILON), v.min(1.0)), sin_theta)
}

/// The unit map direction of image point `uv`, with its sin(theta).
#[inline]
pub(super) fn uv_to_direction(uv: Vec2) -> (Vec3, f32) {
    let theta = circle(0.5 * uv.y); // (cos pi v, sin pi v)
    let phi = circle(uv.x); // (cos 2 pi u, sin 2 pi u)
    let sin_theta = theta.y.max(0.0);
    (
        Vec3::new(phi.y * sin_theta, theta.x, -phi.x * sin_theta),
        sin_theta,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;
    use std::f64::consts::PI;

    #[test]
    fn atan2_turns_is_within_its_bound_of_the_exact_angle() {
        let mut rng = Pcg32::new(1, 1);
        let mut worst = 0.0f64;
        for k in 0..200_000 {
            let (y, x) = (rng.next_f32() * 2.0 - 1.0, rng.next_f32() * 2.0 - 1.0);
            // Every fourth pair has a tiny y: angles just off the axes.
            let s = if k % 4 == 0 { 1e-30 } else { 1.0 };
            let exact = (y as f64 * s).atan2(x as f64) / (2.0 * PI);
            let err = (atan2_turns(y * s as f32, x) as f64 - exact).abs();
            worst = worst.max(err);
        }
        assert!(worst <= 1.5e-7, "worst error {worst} turns");
        assert_eq!(atan2_turns(0.0, 0.0), 0.0);
        assert_eq!(atan2_turns(0.0, 1.0), 0.0);
        assert_eq!(atan2_turns(1.0, 0.0), 0.25);
        assert_eq!(atan2_turns(0.0, -1.0), 0.5);
        assert_eq!(atan2_turns(-1.0, 0.0), -0.25);
        assert!((atan2_turns(1.0, 1.0) - 0.125).abs() < 1e-8);
    }

    #[test]
    fn image_points_and_directions_invert_each_other() {
        let mut rng = Pcg32::new(2, 2);
        for _ in 0..10_000 {
            let uv = Vec2::new(rng.next_f32(), rng.next_f32() * 0.998 + 0.001);
            let (d, sin_theta) = uv_to_direction(uv);
            assert!((d.length() - 1.0).abs() < 1e-6);
            let (back, sin_back) = direction_to_uv(d * 3.0);
            let du = (back.x - uv.x).abs();
            assert!(
                du.min(1.0 - du) < 2e-6 && (back.y - uv.y).abs() < 2e-6,
                "{uv} {back}"
            );
            assert!((sin_theta - sin_back).abs() < 2e-6);
        }
    }
}
