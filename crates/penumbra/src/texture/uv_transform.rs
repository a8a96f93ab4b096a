//! [`UvTransform`]: the affine map a texture applies to texture coordinates before its
//! lookup (MTL `-s`/`-o`, glTF's `KHR_texture_transform`).

use crate::math::Vec2;

/// uv' = (row_u . uv, row_v . uv) + offset, in the renderer's convention (v up from the
/// image's bottom; see the [module docs](super)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// The first row of the linear part: u' = row_u . uv + offset.x.
    pub row_u: Vec2,
    /// The second row: v' = row_v . uv + offset.y.
    pub row_v: Vec2,
    /// The translation.
    pub offset: Vec2,
}

impl UvTransform {
    /// The identity.
    pub const IDENTITY: UvTransform = UvTransform {
        row_u: Vec2::X,
        row_v: Vec2::Y,
        offset: Vec2::ZERO,
    };

    /// uv' = uv * scale + offset, per axis (MTL `-s`, `-o`).
    pub fn scale_offset(scale: Vec2, offset: Vec2) -> UvTransform {
        UvTransform {
            row_u: Vec2::new(scale.x, 0.0),
            row_v: Vec2::new(0.0, scale.y),
            offset,
        }
    }

    /// glTF's `KHR_texture_transform` (offset, counter-clockwise `rotation` in radians,
    /// scale: t = T R S t0 on glTF coordinates, whose v runs down from the image's top), as a
    /// map of this renderer's coordinates (v up): with F(u, v) = (u, 1 - v), F T R S F.
    pub fn gltf(offset: Vec2, rotation: f32, scale: Vec2) -> UvTransform {
        let (s, c) = rotation.sin_cos();
        // glTF's matrix: rows (c sx, s sy) and (-s sx, c sy), then + offset.
        let a = [[c * scale.x, s * scale.y], [-s * scale.x, c * scale.y]];
        // F x = D x + (0, 1) with D = diag(1, -1): F A F x = D A D x + D A (0, 1) + D o + (0, 1).
        UvTransform {
            row_u: Vec2::new(a[0][0], -a[0][1]),
            row_v: Vec2::new(-a[1][0], a[1][1]),
            offset: Vec2::new(a[0][1] + offset.x, 1.0 - a[1][1] - offset.y),
        }
    }

    /// Whether it is the identity.
    pub fn is_identity(&self) -> bool {
        *self == UvTransform::IDENTITY
    }

    /// The transformed coordinates of `uv`.
    #[inline]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        Vec2::new(self.row_u.dot(uv), self.row_v.dot(uv)) + self.offset
    }

    /// 0.5 log2 |det|: how much the map scales lengths in uv, as the geometric mean of its
    /// axes (the MIP level's shift).
    #[inline]
    pub fn log2_length_scale(&self) -> f32 {
        let det = self.row_u.x * self.row_v.y - self.row_u.y * self.row_v.x;
        0.5 * det.abs().log2()
    }

    /// How much the map stretches a step along u and along v (the lengths of its columns).
    pub fn axis_scales(&self) -> Vec2 {
        Vec2::new(
            Vec2::new(self.row_u.x, self.row_v.x).length(),
            Vec2::new(self.row_u.y, self.row_v.y).length(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// glTF's own formula on glTF coordinates, for comparison.
    fn gltf_reference(t: Vec2, offset: Vec2, rotation: f32, scale: Vec2) -> Vec2 {
        let (s, c) = rotation.sin_cos();
        let (x, y) = (t.x * scale.x, t.y * scale.y);
        Vec2::new(c * x + s * y, -s * x + c * y) + offset
    }

    #[test]
    fn gltf_transforms_act_on_flipped_coordinates_as_the_extension_says() {
        let flip = |p: Vec2| Vec2::new(p.x, 1.0 - p.y);
        for (offset, rotation, scale) in [
            (Vec2::ZERO, 0.0, Vec2::ONE),
            (Vec2::new(0.25, -0.5), 0.0, Vec2::new(2.0, 3.0)),
            (Vec2::new(0.1, 0.7), 1.2, Vec2::new(0.5, -2.0)),
            (Vec2::ZERO, std::f32::consts::FRAC_PI_2, Vec2::ONE),
        ] {
            let m = UvTransform::gltf(offset, rotation, scale);
            for p in [Vec2::ZERO, Vec2::new(0.3, 0.9), Vec2::new(-1.5, 2.25)] {
                let ours = m.apply(p);
                let theirs = flip(gltf_reference(flip(p), offset, rotation, scale));
                assert!((ours - theirs).length() < 1e-5, "{ours:?} {theirs:?}");
            }
        }
        assert!(UvTransform::gltf(Vec2::ZERO, 0.0, Vec2::ONE).is_identity());
    }

    #[test]
    fn scale_and_offset_is_per_axis_and_scales_the_level() {
        let m = UvTransform::scale_offset(Vec2::new(2.0, 8.0), Vec2::new(0.5, 0.25));
        assert_eq!(m.apply(Vec2::new(1.0, 1.0)), Vec2::new(2.5, 8.25));
        assert_eq!(m.log2_length_scale(), 2.0);
        assert_eq!(m.axis_scales(), Vec2::new(2.0, 8.0));
    }
}
