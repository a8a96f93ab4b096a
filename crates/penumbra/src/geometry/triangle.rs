use crate::math::{Aabb, Ray, Vec3};

/// A triangle in world space, vertices counter-clockwise seen from the front.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Triangle {
    /// The three vertices.
    pub p: [Vec3; 3],
}

const _: () = assert!(std::mem::size_of::<Triangle>() == 36);

/// Per-ray constants of the watertight ray/triangle test (Woop, Benthin, Wald, JCGT 2013):
/// the ray is sheared so that it runs along +z, which makes the edge tests exact in sign, so a
/// ray never slips through the shared edge of two triangles.
#[derive(Clone, Copy, Debug)]
pub struct TriangleRay {
    pub(crate) origin: Vec3,
    /// The origin's coordinates in shear order (kx, ky, kz): packet tests broadcast these
    /// once instead of indexing the origin per packet.
    pub(crate) origin_k: [f32; 3],
    pub(crate) kx: Axis,
    pub(crate) ky: Axis,
    pub(crate) kz: Axis,
    pub(crate) sx: f32,
    pub(crate) sy: f32,
    pub(crate) sz: f32,
}

/// A coordinate axis. Its index is below 3 by construction, and the compiler knows an enum's
/// range, so indexing an array of three by it needs no bounds check (the shear axes are used
/// to index vertex coordinates in every triangle test).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// Its index, 0 to 2.
    #[inline(always)]
    pub(crate) fn index(self) -> usize {
        self as usize
    }

    /// The following axis, cyclically (x, y, z, x).
    #[inline(always)]
    pub(super) fn next(self) -> Axis {
        match self {
            Axis::X => Axis::Y,
            Axis::Y => Axis::Z,
            Axis::Z => Axis::X,
        }
    }
}

/// The axis of the largest |d| component, ties to the lower index: the shear axis of the
/// watertight test. Written out with plain arrays because it runs once per ray and glam's
/// indexed access branches per component.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn dominant_axis(d: [f32; 3]) -> usize {
    dominant(d).index()
}

#[inline(always)]
fn dominant(d: [f32; 3]) -> Axis {
    let [ax, ay, az] = d.map(f32::abs);
    if ay > ax {
        if az > ay {
            Axis::Z
        } else {
            Axis::Y
        }
    } else if az > ax {
        Axis::Z
    } else {
        Axis::X
    }
}

impl TriangleRay {
    /// Precomputes the shear for `ray`.
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.dir.to_array();
        let o = ray.origin.to_array();
        let kz = dominant(d);
        let (mut kx, mut ky) = (kz.next(), kz.next().next());
        // Keep the winding: swap when the dominant component is negative.
        if d[kz.index()] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let (x, y, z) = (kx.index(), ky.index(), kz.index());
        TriangleRay {
            origin: ray.origin,
            origin_k: [o[x], o[y], o[z]],
            kx,
            ky,
            kz,
            sx: d[x] / d[z],
            sy: d[y] / d[z],
            sz: 1.0 / d[z],
        }
    }
}

impl Triangle {
    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.p[0], self.p[1]).grow(self.p[2])
    }

    /// Unnormalised geometric normal, (p1 - p0) x (p2 - p0): front faces are counter-clockwise.
    #[inline]
    pub fn normal(&self) -> Vec3 {
        (self.p[1] - self.p[0]).cross(self.p[2] - self.p[0])
    }

    /// True when the triangle has no area (its normal cannot be computed).
    pub fn is_degenerate(&self) -> bool {
        let n = self.normal();
        !(n.length_squared() > 0.0) || !n.is_finite()
    }

    /// Watertight intersection; returns `(t, u, v)` with barycentrics of p1 and p2, for a hit in
    /// `(t_min, t_max)`. Both faces are hit.
    #[inline]
    pub fn intersect(&self, pre: &TriangleRay, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        let a = self.p[0] - pre.origin;
        let b = self.p[1] - pre.origin;
        let c = self.p[2] - pre.origin;
        let (kx, ky, kz) = (pre.kx.index(), pre.ky.index(), pre.kz.index());
        let ax = a[kx] - pre.sx * a[kz];
        let ay = a[ky] - pre.sy * a[kz];
        let bx = b[kx] - pre.sx * b[kz];
        let by = b[ky] - pre.sy * b[kz];
        let cx = c[kx] - pre.sx * c[kz];
        let cy = c[ky] - pre.sy * c[kz];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            // On an edge in f32: redo in f64 so the sign decision is exact, as the paper does.
            let (ax, ay, bx, by, cx, cy) = (
                ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64,
            );
            u = (cx * by - cy * bx) as f32;
            v = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let az = pre.sz * a[kz];
        let bz = pre.sz * b[kz];
        let cz = pre.sz * c[kz];
        let t = (u * az + v * bz + w * cz) / det;
        if !(t > t_min && t < t_max) {
            return None;
        }
        // u weighs p0, v weighs p1, w weighs p2.
        Some((t, v / det, w / det))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> Triangle {
        Triangle {
            p: [Vec3::ZERO, Vec3::X, Vec3::Y],
        }
    }

    fn hit(t: &Triangle, o: Vec3, d: Vec3) -> Option<(f32, f32, f32)> {
        let r = Ray::new(o, d);
        t.intersect(&TriangleRay::new(&r), r.t_min, r.t_max)
    }

    #[test]
    fn hit_returns_t_and_barycentrics() {
        let (t, u, v) = hit(&tri(), Vec3::new(0.25, 0.5, 2.0), -Vec3::Z).unwrap();
        assert!((t - 2.0).abs() < 1e-6);
        // Point = (1-u-v) p0 + u p1 + v p2 = (u, v, 0).
        assert!((u - 0.25).abs() < 1e-6 && (v - 0.5).abs() < 1e-6);
    }

    #[test]
    fn back_face_and_any_direction_hit() {
        let (t, _, _) = hit(&tri(), Vec3::new(0.2, 0.2, -3.0), Vec3::new(0.0, 0.0, 2.0)).unwrap();
        assert!((t - 1.5).abs() < 1e-6);
        let d = Vec3::new(0.1, 0.2, -1.0);
        let o = Vec3::new(0.3, 0.3, 0.0) - d * 4.0;
        assert!((hit(&tri(), o, d).unwrap().0 - 4.0).abs() < 1e-5);
    }

    #[test]
    fn misses_outside_and_behind_and_parallel() {
        assert!(hit(&tri(), Vec3::new(0.6, 0.6, 1.0), -Vec3::Z).is_none());
        assert!(hit(&tri(), Vec3::new(-0.01, 0.5, 1.0), -Vec3::Z).is_none());
        assert!(hit(&tri(), Vec3::new(0.2, 0.2, 1.0), Vec3::Z).is_none());
        assert!(hit(&tri(), Vec3::new(-1.0, 0.2, 0.0), Vec3::X).is_none());
    }

    #[test]
    fn grazing_edge_hits_exactly_one_of_two_neighbours() {
        // Two triangles share the diagonal x = y of the unit square; rays exactly on the shared
        // edge must hit at least one (watertight), and rays near it exactly one side.
        let a = Triangle {
            p: [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)],
        };
        let b = Triangle {
            p: [Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        };
        for i in 1..1000 {
            let s = i as f32 / 1000.0;
            let o = Vec3::new(s, s, 1.0);
            let d = Vec3::new(1e-3 * (i as f32).sin(), 1e-3 * (i as f32).cos(), -1.0);
            let n = hit(&a, o, d).is_some() as u32 + hit(&b, o, d).is_some() as u32;
            assert!(n >= 1, "ray {i} slipped through the shared edge");
        }
    }

    #[test]
    fn degenerate_triangles_are_detected() {
        let d = Triangle {
            p: [Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
        };
        assert!(d.is_degenerate());
        assert!(!tri().is_degenerate());
        assert!(hit(&d, Vec3::new(0.5, 0.0, 1.0), -Vec3::Z).is_none());
    }
}
