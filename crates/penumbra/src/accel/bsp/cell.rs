//! A node's cell as a convex polyhedron, for the build's cost model only.
//!
//! With arbitrary planes a node's cell is a convex polytope, not a box. The chance that a ray
//! through a convex cell also passes through a convex part of it is the ratio of their
//! surface areas (Cauchy-Crofton; the basis of the SAH), so the build keeps each cell's faces
//! and clips them by candidate planes. Traversal never sees cells: their rounding can make a
//! cost slightly wrong, never a hit.

use super::plane::Plane;
use glam::DVec3;

/// A convex polyhedron as its faces, each a convex polygon with vertices in counter-clockwise
/// order seen from outside (so that the faces' vector areas sum to zero).
#[derive(Clone, Debug, Default)]
pub(super) struct Cell {
    faces: Vec<Vec<DVec3>>,
}

/// Where the vertices of a clipped polygon go: kept (a child's face) or only measured.
trait Sink {
    fn push(&mut self, v: DVec3);
}

impl Sink for Vec<DVec3> {
    fn push(&mut self, v: DVec3) {
        Vec::push(self, v);
    }
}

/// A sink that keeps nothing (the cap's points, when only areas are wanted).
struct Discard;

impl Sink for Discard {
    fn push(&mut self, _: DVec3) {}
}

/// Newell's area of a polygon fed vertex by vertex, without storing it.
#[derive(Default)]
struct AreaSum {
    first: Option<DVec3>,
    prev: DVec3,
    cross: DVec3,
}

impl Sink for AreaSum {
    fn push(&mut self, v: DVec3) {
        if self.first.is_none() {
            self.first = Some(v);
        } else {
            self.cross += self.prev.cross(v);
        }
        self.prev = v;
    }
}

impl AreaSum {
    /// The vector area: the normal (by the vertex order) times the area.
    fn vector(&self) -> DVec3 {
        match self.first {
            Some(f) => 0.5 * (self.cross + self.prev.cross(f)),
            None => DVec3::ZERO,
        }
    }
}

/// Vector area of a closed polygon.
fn polygon_vector(poly: &[DVec3]) -> DVec3 {
    let mut sum = AreaSum::default();
    for &v in poly {
        sum.push(v);
    }
    sum.vector()
}

/// Signed distance in f64 (rounding here only affects costs).
fn signed(p: &Plane, v: DVec3) -> f64 {
    p.n.as_dvec3().dot(v) - p.d as f64
}

/// Sutherland-Hodgman against one plane: the part of `face` behind goes to `back`, the part
/// in front to `front`, and the points where its boundary meets the plane to `cap`.
fn clip_face(
    face: &[DVec3],
    p: &Plane,
    back: &mut impl Sink,
    front: &mut impl Sink,
    cap: &mut impl Sink,
) {
    for (i, &a) in face.iter().enumerate() {
        let b = face[(i + 1) % face.len()];
        let (sa, sb) = (signed(p, a), signed(p, b));
        if sa <= 0.0 {
            back.push(a);
        }
        if sa >= 0.0 {
            front.push(a);
        }
        if sa == 0.0 {
            cap.push(a);
        }
        if (sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0) {
            let x = a + (b - a) * (sa / (sa - sb));
            back.push(x);
            front.push(x);
            cap.push(x);
        }
    }
}

/// Orders points of a convex polygon lying in the plane with normal `n` by angle around
/// their centroid, counter-clockwise seen from the tip of `n`.
fn order_cap(cap: &mut [DVec3], n: DVec3) {
    let c = cap.iter().copied().sum::<DVec3>() / cap.len() as f64;
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    let angle = |p: &DVec3| (*p - c).dot(v).atan2((*p - c).dot(u));
    cap.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
}

impl Cell {
    /// The box `[min, max]`.
    pub fn from_box(min: DVec3, max: DVec3) -> Cell {
        let corner = |bits: [bool; 3]| {
            DVec3::from_array([0, 1, 2].map(|a| if bits[a] { max[a] } else { min[a] }))
        };
        let mut faces = Vec::with_capacity(6);
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for side in [false, true] {
                let face =
                    [(false, false), (true, false), (true, true), (false, true)].map(|(bu, bv)| {
                        let mut bits = [false; 3];
                        bits[axis] = side;
                        bits[u] = bu;
                        bits[v] = bv;
                        corner(bits)
                    });
                let mut face = face.to_vec();
                // This order faces +axis (u x v = axis): outward on the max side only.
                if !side {
                    face.reverse();
                }
                faces.push(face);
            }
        }
        Cell { faces }
    }

    /// Surface area.
    pub fn area(&self) -> f64 {
        self.faces.iter().map(|f| polygon_vector(f).length()).sum()
    }

    /// Surface areas of the parts behind and in front of `p`, without building them.
    pub fn split_areas(&self, p: &Plane) -> (f64, f64) {
        let (mut back, mut front) = (0.0, 0.0);
        let mut back_vector = DVec3::ZERO;
        for face in &self.faces {
            let (mut b, mut f) = (AreaSum::default(), AreaSum::default());
            clip_face(face, p, &mut b, &mut f, &mut Discard);
            back += b.vector().length();
            front += f.vector().length();
            back_vector += b.vector();
        }
        // The part behind is closed by the cap, and a closed surface's vector areas sum to
        // zero: the cap's area is what the other faces leave over, with no need to order it.
        let cap = back_vector.length();
        (back + cap, front + cap)
    }

    /// The parts behind and in front of `p`.
    pub fn split(&self, p: &Plane) -> (Cell, Cell) {
        let (mut back, mut front) = (Cell::default(), Cell::default());
        let mut cap = Vec::new();
        for face in &self.faces {
            let (mut b, mut f) = (Vec::new(), Vec::new());
            clip_face(face, p, &mut b, &mut f, &mut cap);
            for (cell, part) in [(&mut back, b), (&mut front, f)] {
                if part.len() >= 3 {
                    cell.faces.push(part);
                }
            }
        }
        if cap.len() >= 3 {
            // Outward is along the normal for the part behind, against it for the other.
            order_cap(&mut cap, p.n.as_dvec3());
            back.faces.push(cap.clone());
            cap.reverse();
            front.faces.push(cap);
        }
        (back, front)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    #[test]
    fn splitting_a_cube_conserves_area_plus_twice_the_cap() {
        let cube = Cell::from_box(DVec3::ZERO, DVec3::ONE);
        assert!((cube.area() - 6.0).abs() < 1e-12);
        // Axis plane at x = 0.25: faces 1 + 4 * 0.25 + cap 1, and 1 + 4 * 0.75 + 1.
        let p = Plane::axis(0, 0.25).unwrap();
        let (b, f) = cube.split_areas(&p);
        assert!((b - 3.0).abs() < 1e-9 && (f - 5.0).abs() < 1e-9, "{b} {f}");
        // The diagonal plane x + y + z = 1.5 cuts a regular hexagon of side sqrt(2)/2.
        let diag = Plane {
            n: Vec3::ONE.normalize(),
            d: (1.5 / 3f64.sqrt()) as f32,
        };
        let hexagon = 1.5 * 3f64.sqrt() * 0.5;
        let (b, f) = cube.split_areas(&diag);
        assert!((b - (3.0 + hexagon)).abs() < 1e-6, "{b}");
        assert!((f - (3.0 + hexagon)).abs() < 1e-6, "{f}");
        // The built halves measure the same as the streamed areas, and are closed and
        // oriented outward: their vector areas sum to zero.
        let (cb, cf) = cube.split(&diag);
        assert!((cb.area() - b).abs() < 1e-9 && (cf.area() - f).abs() < 1e-9);
        for part in [&cb, &cf, &cb.split(&p).0, &cf.split(&p).1] {
            let sum: DVec3 = part.faces.iter().map(|f| polygon_vector(f)).sum();
            assert!(sum.length() < 1e-9, "{sum:?}");
        }
    }

    #[test]
    fn a_plane_missing_the_cell_leaves_one_side_empty() {
        let cube = Cell::from_box(DVec3::ZERO, DVec3::ONE);
        let p = Plane::axis(2, 5.0).unwrap();
        let (b, f) = cube.split_areas(&p);
        assert!((b - 6.0).abs() < 1e-12 && f == 0.0);
        let (cb, cf) = cube.split(&p);
        assert_eq!((cb.faces.len(), cf.faces.len()), (6, 0));
    }
}
