//! pbrt-v4's image infinite lights use the equal-area octahedral square mapping of Clarberg,
//! "Fast equal-area mapping of the (hemi)sphere using SIMD", JGT 13(3) (2008), not the
//! equirectangular one: the square's centre is +z, its corners -z, the diamond between them
//! the equator. penumbra samples equirectangular maps, so the square is resampled into one
//! (twice its side wide, its side high, bilinear lookups).

use crate::math::{Vec2, Vec3};

/// The unit direction of point `p` of the unit square (what pbrt-v4 evaluates; here it
/// checks [`sphere_to_square`]).
#[cfg(test)]
pub(super) fn square_to_sphere(p: Vec2) -> Vec3 {
    let (u, v) = (2.0 * p.x - 1.0, 2.0 * p.y - 1.0);
    let (up, vp) = (u.abs(), v.abs());
    let signed_distance = 1.0 - (up + vp);
    let r = 1.0 - signed_distance.abs();
    let phi = if r == 0.0 { 1.0 } else { (vp - up) / r + 1.0 } * std::f32::consts::FRAC_PI_4;
    let z = (1.0 - r * r).copysign(signed_distance);
    let s = r * (2.0 - r * r).max(0.0).sqrt();
    Vec3::new(phi.cos().copysign(u) * s, phi.sin().copysign(v) * s, z)
}

/// The point of the unit square that unit direction `d` maps to (the inverse of
/// [`square_to_sphere`]).
pub(super) fn sphere_to_square(d: Vec3) -> Vec2 {
    let (x, y, z) = (d.x.abs(), d.y.abs(), d.z.abs());
    let r = (1.0 - z).max(0.0).sqrt();
    let (a, b) = (x.max(y), x.min(y));
    let t = if a == 0.0 { 0.0 } else { b / a };
    let mut phi = t.atan() * std::f32::consts::FRAC_2_PI;
    if x < y {
        phi = 1.0 - phi;
    }
    let mut v = phi * r;
    let mut u = r - v;
    if d.z < 0.0 {
        (u, v) = (1.0 - v, 1.0 - u);
    }
    Vec2::new(0.5 * (u.copysign(d.x) + 1.0), 0.5 * (v.copysign(d.y) + 1.0))
}

/// Bilinear lookup of a square image of `side` texels (RGB, rows from the top) at `p`:
/// pbrt's image coordinates, (0, 0) the top-left corner.
pub(super) fn lookup(rgb: &[f32], side: usize, p: Vec2) -> Vec3 {
    let texel = |x: isize, y: isize| {
        let c = |v: isize| v.clamp(0, side as isize - 1) as usize;
        let i = 3 * (c(y) * side + c(x));
        Vec3::new(rgb[i], rgb[i + 1], rgb[i + 2])
    };
    let (fx, fy) = (p.x * side as f32 - 0.5, p.y * side as f32 - 0.5);
    let (x0, y0) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - x0, fy - y0);
    let (x0, y0) = (x0 as isize, y0 as isize);
    let top = texel(x0, y0) * (1.0 - tx) + texel(x0 + 1, y0) * tx;
    let bottom = texel(x0, y0 + 1) * (1.0 - tx) + texel(x0 + 1, y0 + 1) * tx;
    top * (1.0 - ty) + bottom * ty
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    #[test]
    fn the_mapping_inverts_and_puts_the_poles_where_pbrt_does() {
        assert!((square_to_sphere(Vec2::splat(0.5)) - Vec3::Z).length() < 1e-6);
        for corner in [Vec2::ZERO, Vec2::ONE, Vec2::new(0.0, 1.0)] {
            assert!((square_to_sphere(corner) + Vec3::Z).length() < 1e-6);
        }
        // The diamond's right corner is the equator's +x.
        assert!((square_to_sphere(Vec2::new(1.0, 0.5)) - Vec3::X).length() < 1e-6);
        let mut rng = Pcg32::new(7, 1);
        for _ in 0..10_000 {
            let p = Vec2::new(rng.next_f32(), rng.next_f32());
            let d = square_to_sphere(p);
            assert!((d.length() - 1.0).abs() < 1e-5, "{p}: {d}");
            let q = sphere_to_square(d);
            assert!((q - p).abs().max_element() < 1e-4, "{p} -> {d} -> {q}");
        }
    }

    #[test]
    fn equal_areas_of_the_square_are_equal_solid_angles() {
        // The fraction of uniform square points in the cap z > 0.5 is the cap's share of the
        // sphere, (1 - 0.5) / 2.
        let mut rng = Pcg32::new(3, 5);
        let n = 200_000;
        let inside = (0..n)
            .filter(|_| square_to_sphere(Vec2::new(rng.next_f32(), rng.next_f32())).z > 0.5)
            .count();
        let share = inside as f64 / n as f64;
        assert!((share - 0.25).abs() < 0.005, "{share}");
    }
}
