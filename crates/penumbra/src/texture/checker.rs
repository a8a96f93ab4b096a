//! A procedural checkerboard in uv, box-filtered over the footprint in closed form (the
//! floor of Kensler's business-card ray tracer, antialiased as pbrt-v3's checkerboard is).

use super::footprint::Footprint;
use crate::math::{Vec2, Vec3, Vec4};

/// Checks of two colours in uv: check (i, j) = (floor(u scale.x), floor(v scale.y)) is
/// `even` where i + j is even and `odd` where it is odd.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checkerboard {
    /// The colour of check (0, 0) and of every check an even number of steps from it (linear).
    pub even: Vec3,
    /// The colour of the other checks (linear).
    pub odd: Vec3,
    /// Checks per unit of u and of v.
    pub scale: Vec2,
}

/// Footprints wider than this many checks average to the two colours' mean: beyond it the
/// closed form would only add f32 rounding.
const WIDEST: f32 = 1.0e6;

impl Checkerboard {
    /// The colour at `uv` (alpha 1), averaged over the square box `footprint` wide centred
    /// there.
    ///
    /// Where the box lies within one check (always for [`Footprint::POINT`]) the average is
    /// that check's colour, read directly. Otherwise the box average of the checker is exact:
    /// along each axis the fraction of odd stripes is the integral of a square wave over the
    /// box's side, and the fraction of odd checks in the box is that of an exclusive or of the
    /// two axes, fx + fy - 2 fx fy.
    #[inline]
    pub fn eval(&self, uv: Vec2, footprint: Footprint) -> Vec4 {
        let p = uv * self.scale;
        let width = footprint.log2_uv_width.exp2();
        let half = 0.5 * width * self.scale.abs();
        let (lo, hi) = (p - half, p + half);
        let odd = if !(width > 0.0) || (lo.floor() == hi.floor()) {
            odd_parity(p)
        } else {
            let fx = odd_fraction(lo.x, 2.0 * half.x);
            let fy = odd_fraction(lo.y, 2.0 * half.y);
            fx + fy - 2.0 * fx * fy
        };
        self.even.lerp(self.odd, odd).extend(1.0)
    }
}

/// 1 in the odd checks, 0 in the even ones.
#[inline]
fn odd_parity(p: Vec2) -> f32 {
    // `as` saturates: a coordinate beyond i64 reads some check, never panics.
    ((p.x.floor() as i64).wrapping_add(p.y.floor() as i64) & 1) as f32
}

/// The fraction of [start, start + width] (width > 0) in odd stripes [2k + 1, 2k + 2).
#[inline]
fn odd_fraction(start: f32, width: f32) -> f32 {
    if !(width < WIDEST) || !start.is_finite() {
        return 0.5;
    }
    // The stripes have period 2: moving the start into [0, 2) keeps the integral's terms
    // small, so their difference keeps its precision.
    let start = start - 2.0 * (0.5 * start).floor();
    let fraction = (odd_length_to(start + width) - odd_length_to(start)) / width;
    fraction.clamp(0.0, 1.0)
}

/// The length of [0, x] in odd stripes (x >= 0): one per whole period, plus the part of the
/// last period past its even half.
#[inline]
fn odd_length_to(x: f32) -> f32 {
    let periods = (0.5 * x).floor();
    periods + (x - 2.0 * periods - 1.0).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    const BOARD: Checkerboard = Checkerboard {
        even: Vec3::new(0.9, 0.8, 0.1),
        odd: Vec3::new(0.1, 0.2, 0.6),
        scale: Vec2::new(4.0, 2.0),
    };

    fn box_footprint(uv_width: f32) -> Footprint {
        Footprint {
            log2_uv_width: uv_width.log2(),
        }
    }

    #[test]
    fn point_values() {
        let at = |u, v| BOARD.eval(Vec2::new(u, v), Footprint::POINT);
        assert_eq!(at(0.1, 0.1), BOARD.even.extend(1.0));
        assert_eq!(at(0.3, 0.1), BOARD.odd.extend(1.0), "check (1, 0)");
        assert_eq!(at(0.3, 0.6), BOARD.even.extend(1.0), "check (1, 1)");
        assert_eq!(at(-0.1, 0.1), BOARD.odd.extend(1.0), "check (-1, 0)");
        assert_eq!(at(-0.1, -0.1), BOARD.even.extend(1.0), "check (-1, -1)");
        assert_eq!(at(f32::MAX, f32::NAN).w, 1.0, "no panic out of range");
    }

    /// The fraction of odd checks in a box, by brute force on a fine grid of its points.
    fn brute_force_odd(lo: Vec2, size: Vec2) -> f64 {
        let n = 600;
        let mut odd = 0u32;
        for i in 0..n {
            for j in 0..n {
                let x = lo.x as f64 + (i as f64 + 0.5) / n as f64 * size.x as f64;
                let y = lo.y as f64 + (j as f64 + 0.5) / n as f64 * size.y as f64;
                odd += ((x.floor() as i64 + y.floor() as i64) & 1) as u32;
            }
        }
        odd as f64 / (n * n) as f64
    }

    #[test]
    fn the_filtered_value_is_the_box_average() {
        let mut rng = Pcg32::new(11, 2);
        for _ in 0..40 {
            let uv = Vec2::new(rng.next_f32() * 6.0 - 3.0, rng.next_f32() * 6.0 - 3.0);
            let width = 0.05 + rng.next_f32();
            let got = BOARD.eval(uv, box_footprint(width));
            let half = 0.5 * width * BOARD.scale;
            let p = brute_force_odd(uv * BOARD.scale - half, 2.0 * half);
            let want = BOARD.even.as_dvec3() * (1.0 - p) + BOARD.odd.as_dvec3() * p;
            assert!(
                (got.truncate().as_dvec3() - want).abs().max_element() < 3e-3,
                "uv {uv} width {width}: {got} vs {want}"
            );
            assert_eq!(got.w, 1.0);
        }
    }

    #[test]
    fn a_wide_footprint_averages_the_two_colours() {
        let mean = (0.5 * (BOARD.even + BOARD.odd)).extend(1.0);
        // Two checks along v and four along u are whole periods: exactly half odd anywhere.
        for uv in [Vec2::new(0.13, -0.71), Vec2::new(5.5, 2.25)] {
            let got = BOARD.eval(uv, box_footprint(1.0));
            assert!((got - mean).abs().max_element() < 1e-5, "{uv}: {got}");
            let wide = BOARD.eval(uv, box_footprint(37.3));
            assert!((wide - mean).abs().max_element() < 0.02, "{uv}: {wide}");
            let widest = BOARD.eval(uv, box_footprint(1e9));
            assert!((widest - mean).abs().max_element() < 1e-6, "{uv}: {widest}");
        }
    }

    #[test]
    fn a_box_within_one_check_reads_that_check() {
        let inside = Vec2::new(0.125, 0.25); // the centre of check (0, 0)
        let got = BOARD.eval(inside, box_footprint(0.2));
        assert_eq!(got, BOARD.eval(inside, Footprint::POINT));
        // Straddling the edge u = 0.25 at its middle: half of each colour.
        let edge = BOARD.eval(Vec2::new(0.25, 0.25), box_footprint(0.1));
        let half = (0.5 * (BOARD.even + BOARD.odd)).extend(1.0);
        assert!((edge - half).abs().max_element() < 1e-5, "{edge}");
    }
}
