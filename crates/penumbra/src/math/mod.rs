//! Math types: glam vectors re-exported, plus the renderer's own [`Ray`], [`Aabb`] and
//! [`Transform`].

mod aabb;
pub mod lanes;
mod motion;
mod ray;
mod transform;

pub use aabb::Aabb;
pub use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
pub use motion::{Decomposed, Motion};
pub use ray::Ray;
pub use transform::{elementary, Transform};

/// `x.floor()`, bit for bit, without the libm call that baseline x86-64 makes of it (it has
/// no rounding instruction before SSE4.1): texture lookups take two per bilinear tap pair.
#[inline]
pub fn floor(x: f32) -> f32 {
    // From 2^23 up every float is an integer; NaN and infinities pass too.
    if !(x.abs() < 8_388_608.0) {
        return x;
    }
    let t = x as i32 as f32;
    // Truncation rounds negative values up; `copysign` keeps -0.0 and -0.x -> -1 exact.
    if t > x {
        t - 1.0
    } else {
        t.copysign(x)
    }
}

/// [`surface_offset`] relative to the magnitude of the point.
pub const SURFACE_OFFSET: f32 = 1.0e-4;

/// Offset distance for secondary rays leaving a surface at `p`, along its geometric normal.
///
/// Scaled by the magnitude of the point because f32 intersection error grows with it: a fixed
/// epsilon either causes acne far from the origin or light leaks through thin objects near it.
/// The constant is some 100x the error bound of our intersection routines (which reproject hit
/// points onto the surface), and far below any feature size of a sensible scene.
#[inline]
pub fn surface_offset(p: Vec3) -> f32 {
    SURFACE_OFFSET * p.abs().max_element().max(1.0)
}

/// Moves `p` off the surface with geometric normal `ng` toward the side `dir` points to.
/// Lane twin: `offset_ray_origin` in `integrator/path/lanes/vertex.rs`.
#[inline]
pub fn offset_ray_origin(p: Vec3, ng: Vec3, dir: Vec3) -> Vec3 {
    let off = ng * surface_offset(p);
    if ng.dot(dir) >= 0.0 {
        p + off
    } else {
        p - off
    }
}

/// Builds an orthonormal basis (t, b) around a unit vector `n` (Duff et al. 2017).
/// Lane twin: `to_world` in `integrator/path/lanes/vertex.rs`, which inlines it.
#[inline]
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_is_the_standard_floor_bit_for_bit() {
        let mut x = vec![
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            8_388_607.5,
            -8_388_607.5,
        ];
        x.extend([
            8_388_608.0,
            -8_388_609.0,
            1e30,
            -1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ]);
        x.extend([
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            0.999_999_94,
            -0.999_999_94,
        ]);
        let mut rng = crate::sampling::Pcg32::new(3, 9);
        x.extend((0..100_000).map(|_| (rng.next_f32() - 0.5) * 4000.0));
        for v in x {
            assert_eq!(floor(v).to_bits(), v.floor().to_bits(), "{v}");
        }
        assert!(floor(f32::NAN).is_nan());
    }

    #[test]
    fn basis_is_orthonormal() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let (t, b) = orthonormal_basis(n);
            assert!((t.length() - 1.0).abs() < 1e-5);
            assert!((b.length() - 1.0).abs() < 1e-5);
            assert!(t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5 && t.dot(b).abs() < 1e-5);
        }
    }

    #[test]
    fn offset_moves_to_the_side_of_the_direction() {
        let p = Vec3::new(100.0, 0.0, 0.0);
        let up = offset_ray_origin(p, Vec3::Y, Vec3::new(0.0, 1.0, 1.0));
        let down = offset_ray_origin(p, Vec3::Y, Vec3::new(0.0, -1.0, 1.0));
        assert!(up.y > 0.0 && down.y < 0.0);
        assert!((up.y - 1.0e-2).abs() < 1e-6, "offset scales with |p|");
    }
}
