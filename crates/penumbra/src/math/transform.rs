use glam::{DMat4, DVec3, Mat3, Mat4, Vec3};

/// An invertible affine transform with its inverse, both kept in f32 for the hot path.
///
/// Built from an f64 matrix so that long chains of scene-file transforms and the inversion keep
/// full f32 precision in the result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    m: Mat4,
    m_inv: Mat4,
    /// Inverse transpose of the linear part, for normals.
    normal: Mat3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform {
        m: Mat4::IDENTITY,
        m_inv: Mat4::IDENTITY,
        normal: Mat3::IDENTITY,
    };

    /// Wraps an affine matrix; `None` when it is singular (or not finite).
    pub fn from_matrix(m: DMat4) -> Option<Transform> {
        let det = m.determinant();
        // Relative test: a scale by 1e-3 on every axis is fine, a collapsed axis is not.
        let scale = m.x_axis.truncate().length()
            * m.y_axis.truncate().length()
            * m.z_axis.truncate().length();
        if !det.is_finite() || !m.is_finite() || det.abs() <= 1e-12 * scale || scale == 0.0 {
            return None;
        }
        let inv = m.inverse();
        let normal = Mat3::from_mat4(inv.transpose().as_mat4());
        Some(Transform {
            m: m.as_mat4(),
            m_inv: inv.as_mat4(),
            normal,
        })
    }

    /// The forward matrix.
    pub fn matrix(&self) -> Mat4 {
        self.m
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Transform {
        Transform {
            m: self.m_inv,
            m_inv: self.m,
            normal: Mat3::from_mat4(self.m.transpose()),
        }
    }

    /// Transforms a point.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.m.transform_point3(p)
    }

    /// Transforms a direction (no translation).
    #[inline]
    pub fn vector(&self, v: Vec3) -> Vec3 {
        self.m.transform_vector3(v)
    }

    /// Transforms a surface normal by the inverse transpose (not normalised).
    #[inline]
    pub fn normal(&self, n: Vec3) -> Vec3 {
        self.normal * n
    }

    /// Applies the inverse to a point.
    #[inline]
    pub fn inv_point(&self, p: Vec3) -> Vec3 {
        self.m_inv.transform_point3(p)
    }

    /// Applies the inverse to a direction.
    #[inline]
    pub fn inv_vector(&self, v: Vec3) -> Vec3 {
        self.m_inv.transform_vector3(v)
    }

    /// If the linear part is a rotation times a uniform scale `s` (possibly with reflection),
    /// returns `s`: such transforms map spheres to spheres.
    pub fn uniform_scale(&self) -> Option<f32> {
        let l = Mat3::from_mat4(self.m);
        let gram = l.transpose() * l;
        let s2 = gram.x_axis.x;
        let close = |a: f32, b: f32| (a - b).abs() <= 1e-5 * s2.abs().max(f32::MIN_POSITIVE);
        let diag_equal = close(gram.y_axis.y, s2) && close(gram.z_axis.z, s2);
        let off_zero = close(gram.x_axis.y + s2, s2)
            && close(gram.x_axis.z + s2, s2)
            && close(gram.y_axis.z + s2, s2);
        (diag_equal && off_zero).then(|| s2.sqrt())
    }

    /// The half-extents along the world axes of the image of the unit ball: row norms of the
    /// linear part. The image of a sphere of radius r is bounded by `center +- r * this`.
    pub fn ball_half_extent(&self) -> Vec3 {
        let l = Mat3::from_mat4(self.m).transpose();
        Vec3::new(l.x_axis.length(), l.y_axis.length(), l.z_axis.length())
    }
}

/// Builders for the elementary f64 matrices of scene files.
pub mod elementary {
    use super::*;

    /// Translation by (x, y, z).
    pub fn translate(x: f64, y: f64, z: f64) -> DMat4 {
        DMat4::from_translation(DVec3::new(x, y, z))
    }

    /// Scale by (x, y, z).
    pub fn scale(x: f64, y: f64, z: f64) -> DMat4 {
        DMat4::from_scale(DVec3::new(x, y, z))
    }

    /// Rotation by `degrees` counter-clockwise about `axis` (normalised here); `None` for a
    /// zero or non-finite axis.
    pub fn rotate(axis: DVec3, degrees: f64) -> Option<DMat4> {
        let len = axis.length();
        if !(len.is_finite() && len > 0.0) {
            return None;
        }
        Some(DMat4::from_axis_angle(axis / len, degrees.to_radians()))
    }
}

#[cfg(test)]
mod tests {
    use super::elementary::*;
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn translate_then_rotate_differs_from_rotate_then_translate() {
        // Right-multiplication as in OpenGL: T * R applies R first, then T.
        let t = translate(1.0, 0.0, 0.0);
        let r = rotate(DVec3::Z, 90.0).unwrap();
        let tr = Transform::from_matrix(t * r).unwrap();
        let rt = Transform::from_matrix(r * t).unwrap();
        let p = Vec3::new(1.0, 0.0, 0.0);
        // R first: (1,0,0) -> (0,1,0), then T: (1,1,0).
        assert!(close(tr.point(p), Vec3::new(1.0, 1.0, 0.0)));
        // T first: (2,0,0), then R: (0,2,0).
        assert!(close(rt.point(p), Vec3::new(0.0, 2.0, 0.0)));
    }

    #[test]
    fn rotation_axis_is_normalised_and_counter_clockwise() {
        let r = Transform::from_matrix(rotate(DVec3::new(0.0, 0.0, 5.0), 90.0).unwrap()).unwrap();
        assert!(close(r.vector(Vec3::X), Vec3::Y));
        assert!(rotate(DVec3::ZERO, 10.0).is_none());
    }

    #[test]
    fn normals_use_the_inverse_transpose() {
        // Squash y: the plane x + y = 0 has normal (1,1,0); under scale(1, 0.5, 1) the plane
        // becomes x + 2y = 0, with normal (1,2,0).
        let s = Transform::from_matrix(scale(1.0, 0.5, 1.0)).unwrap();
        let n = s.normal(Vec3::new(1.0, 1.0, 0.0)).normalize();
        assert!(close(n, Vec3::new(1.0, 2.0, 0.0).normalize()));
        // A tangent of the plane stays perpendicular to the transformed normal.
        let tangent = s.vector(Vec3::new(1.0, -1.0, 0.0));
        assert!(tangent.dot(n).abs() < 1e-6);
    }

    #[test]
    fn singular_transforms_are_refused() {
        assert!(Transform::from_matrix(scale(1.0, 0.0, 1.0)).is_none());
        assert!(Transform::from_matrix(scale(1.0, f64::NAN, 1.0)).is_none());
        assert!(Transform::from_matrix(scale(1e-3, 1e-3, 1e-3)).is_some());
    }

    #[test]
    fn inverse_round_trips() {
        let m = translate(1.0, 2.0, 3.0)
            * rotate(DVec3::new(1.0, 1.0, 0.0), 33.0).unwrap()
            * scale(2.0, 0.5, 3.0);
        let t = Transform::from_matrix(m).unwrap();
        let p = Vec3::new(0.3, -0.7, 1.1);
        assert!(close(t.inv_point(t.point(p)), p));
        assert!(close(t.inverse().point(t.point(p)), p));
    }

    #[test]
    fn uniform_scale_detects_similarities() {
        let sim = translate(1.0, 0.0, 0.0) * rotate(DVec3::Y, 30.0).unwrap() * scale(2.0, 2.0, 2.0);
        assert!(
            (Transform::from_matrix(sim)
                .unwrap()
                .uniform_scale()
                .unwrap()
                - 2.0)
                .abs()
                < 1e-5
        );
        let ell = rotate(DVec3::Y, 30.0).unwrap() * scale(2.0, 1.0, 2.0);
        assert!(Transform::from_matrix(ell)
            .unwrap()
            .uniform_scale()
            .is_none());
    }

    #[test]
    fn ball_extent_bounds_an_ellipsoid() {
        let m = rotate(DVec3::Z, 45.0).unwrap() * scale(2.0, 1.0, 1.0);
        let t = Transform::from_matrix(m).unwrap();
        let e = t.ball_half_extent();
        // x extent of the rotated 2x1 ellipse: sqrt((2 cos45)^2 + (1 sin45)^2) = sqrt(2.5).
        assert!((e.x - 2.5f32.sqrt()).abs() < 1e-5 && (e.z - 1.0).abs() < 1e-6);
    }
}
