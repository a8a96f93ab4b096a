//! An axis-aligned box in object space (`box`), six faces: part `2 axis + 1` is the face at
//! the maximum of that axis, `2 axis` the one at its minimum.

use super::primitive::{LocalSurface, MAX_PARTS};
use crate::math::{Aabb, Ray, Vec2, Vec3};

/// The box between corners `min` and `max` (every side > 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// Lowest corner.
    pub min: Vec3,
    /// Highest corner.
    pub max: Vec3,
}

/// Per face (part): the unit directions of u and v, chosen so that `du x dv` is the outward
/// normal and v runs up (+y) on the four sides.
const FACE_UV: [(Vec3, Vec3); MAX_PARTS] = [
    (Vec3::Z, Vec3::Y),     // -x
    (Vec3::NEG_Z, Vec3::Y), // +x
    (Vec3::X, Vec3::Z),     // -y
    (Vec3::X, Vec3::NEG_Z), // +y
    (Vec3::NEG_X, Vec3::Y), // -z
    (Vec3::X, Vec3::Y),     // +z
];

impl Cuboid {
    /// Nearest hit inside the ray's range (object space) and its face: the face the ray
    /// enters by, or from inside the one it leaves by.
    pub fn intersect(&self, ray: &Ray) -> Option<(f32, u32)> {
        let (o, d) = (ray.origin, ray.dir);
        let (mut near, mut far) = (f32::NEG_INFINITY, f32::INFINITY);
        let (mut near_face, mut far_face) = (0u32, 0u32);
        for a in 0..3 {
            let (lo, hi) = (self.min[a], self.max[a]);
            if d[a] == 0.0 {
                // Parallel to this slab: inside it or never.
                if o[a] < lo || o[a] > hi {
                    return None;
                }
                continue;
            }
            let inv = 1.0 / d[a];
            let (t_lo, t_hi) = ((lo - o[a]) * inv, (hi - o[a]) * inv);
            let (t0, f0, t1, f1) = if t_lo <= t_hi {
                (t_lo, 2 * a as u32, t_hi, 2 * a as u32 + 1)
            } else {
                (t_hi, 2 * a as u32 + 1, t_lo, 2 * a as u32)
            };
            if t0 > near {
                (near, near_face) = (t0, f0);
            }
            if t1 < far {
                (far, far_face) = (t1, f1);
            }
        }
        if near > far {
            return None;
        }
        if near > ray.t_min && near < ray.t_max {
            Some((near, near_face))
        } else if far > ray.t_min && far < ray.t_max {
            Some((far, far_face))
        } else {
            None
        }
    }

    /// Bounding box: itself.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.min, self.max)
    }

    /// The surface at `p` on face `part`: the point on the face's plane, clamped to it;
    /// outward normal; uv from 0 to 1 across the face (see `FACE_UV`).
    pub fn surface(&self, p: Vec3, part: u32) -> LocalSurface {
        let part = part.min(MAX_PARTS as u32 - 1) as usize;
        let axis = part / 2;
        let mut q = p.clamp(self.min, self.max);
        q[axis] = if part % 2 == 1 {
            self.max[axis]
        } else {
            self.min[axis]
        };
        let mut n = Vec3::ZERO;
        n[axis] = if part % 2 == 1 { 1.0 } else { -1.0 };
        let (du, dv) = FACE_UV[part];
        let size = self.max - self.min;
        // Along a unit axis e (+ or -), 0 at the face's edge where e points from.
        let coord = |e: Vec3| {
            let k = e.abs().max_position();
            let x = (q[k] - self.min[k]) / size[k];
            if e[k] > 0.0 {
                x
            } else {
                1.0 - x
            }
        };
        LocalSurface {
            p: q,
            n,
            uv: Vec2::new(coord(du), coord(dv)),
            dpdu: du * size,
            dpdv: dv * size,
        }
    }

    /// Area of each face.
    pub fn part_areas(&self) -> [f32; MAX_PARTS] {
        let s = self.max - self.min;
        let (x, y, z) = (s.y * s.z, s.x * s.z, s.x * s.y);
        [x, x, y, y, z, z]
    }

    /// A point of face `part` uniform from `u`, with its outward normal.
    pub fn sample_part(&self, part: u32, u: Vec2) -> (Vec3, Vec3) {
        let part = part.min(MAX_PARTS as u32 - 1) as usize;
        let axis = part / 2;
        let (du, dv) = FACE_UV[part];
        let size = self.max - self.min;
        let mut p = self.min;
        for (e, t) in [(du, u.x), (dv, u.y)] {
            let k = e.abs().max_position();
            p[k] = if e[k] > 0.0 {
                self.min[k] + t * size[k]
            } else {
                self.max[k] - t * size[k]
            };
        }
        let mut n = Vec3::ZERO;
        if part % 2 == 1 {
            p[axis] = self.max[axis];
            n[axis] = 1.0;
        } else {
            p[axis] = self.min[axis];
            n[axis] = -1.0;
        }
        (p, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: Cuboid = Cuboid {
        min: Vec3::new(-1.0, 0.0, 2.0),
        max: Vec3::new(1.0, 3.0, 2.5),
    };

    #[test]
    fn faces_are_entered_and_left() {
        let r = Ray::new(Vec3::new(-5.0, 1.0, 2.2), Vec3::X);
        assert_eq!(B.intersect(&r), Some((4.0, 0)));
        let inside = Ray::new(Vec3::new(0.0, 1.0, 2.2), Vec3::Y);
        assert_eq!(B.intersect(&inside), Some((2.0, 3)));
        let miss = Ray::new(Vec3::new(-5.0, 1.0, 3.0), Vec3::X);
        assert_eq!(B.intersect(&miss), None);
        let diag = Ray::new(Vec3::new(0.0, 1.0, 10.0), Vec3::new(0.0, 0.0, -2.0));
        assert_eq!(B.intersect(&diag), Some((3.75, 5)));
    }

    #[test]
    fn normals_uvs_and_samples_agree_per_face() {
        for part in 0..6u32 {
            for (i, j) in [(0.1f32, 0.2f32), (0.7, 0.9), (0.5, 0.5)] {
                let (p, n) = B.sample_part(part, Vec2::new(i, j));
                let s = B.surface(p, part);
                assert_eq!(s.n, n);
                assert!((s.p - p).length() < 1e-6);
                assert!(
                    (s.uv - Vec2::new(i, j)).length() < 1e-5,
                    "{part} {:?}",
                    s.uv
                );
                assert!((s.dpdu.cross(s.dpdv).normalize() - n).length() < 1e-6);
                // The point is on the face's plane at the outside.
                let axis = part as usize / 2;
                let want = if part % 2 == 1 {
                    B.max[axis]
                } else {
                    B.min[axis]
                };
                assert_eq!(p[axis], want);
            }
        }
    }
}
