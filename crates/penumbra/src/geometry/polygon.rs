//! A planar polygon, convex or not (`polygon`), in world space (an affine map keeps a planar
//! polygon planar, so the transform is applied to its vertices). Rays meet its plane and an
//! even-odd point-in-polygon test in the polygon's own 2D frame decides the hit; an ear-clipping
//! triangulation serves area sampling only.

use super::primitive::LocalSurface;
use crate::math::{Aabb, Ray, Vec2, Vec3};
use glam::{DVec2, DVec3};

/// Most vertices a polygon may have (triangulation is quadratic to cubic in it).
pub const MAX_POLYGON_VERTICES: usize = 256;

/// Why vertices do not make a polygon.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolygonError {
    /// Fewer than three vertices, or more than [`MAX_POLYGON_VERTICES`].
    #[error("a polygon needs 3 to {MAX_POLYGON_VERTICES} vertices, got {0}")]
    VertexCount(usize),
    /// A vertex that is not finite.
    #[error("vertex {0} is not finite")]
    NotFinite(usize),
    /// Two consecutive vertices at the same place.
    #[error("degenerate polygon: vertices {0} and {1} coincide")]
    Coincident(usize, usize),
    /// No area (all vertices on a line).
    #[error("degenerate polygon: its vertices are collinear (no area)")]
    NoArea,
    /// A vertex off the plane of the others.
    #[error("polygon is not planar: vertex {vertex} is {distance} off the plane of the others (more than {tolerance})")]
    NotPlanar {
        /// Its index in the polygon.
        vertex: usize,
        /// Distance from the best plane.
        distance: f32,
        /// The tolerance: 1e-4 of the polygon's size.
        tolerance: f32,
    },
    /// Edges that cross or touch (the polygon is not simple).
    #[error("polygon is not simple: edges {0} and {1} cross or touch")]
    SelfIntersecting(usize, usize),
}

/// A simple planar polygon with counter-clockwise front (about `normal`).
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    /// The first vertex: the frame's origin.
    pub origin: Vec3,
    /// Unit normal (Newell's, from the vertex order: counter-clockwise is front).
    pub normal: Vec3,
    /// The frame's first axis: along the first edge.
    pub u_axis: Vec3,
    /// `normal x u_axis`.
    pub v_axis: Vec3,
    /// Vertices in the world.
    pub vertices: Vec<Vec3>,
    /// Vertices in the frame.
    pub points: Vec<Vec2>,
    /// Ear-clipping triangulation (indices into `vertices`, counter-clockwise).
    pub triangles: Vec<[u32; 3]>,
    /// Lowest frame coordinates and the extent of the vertices: uv spans [0, 1] over it.
    pub uv_lo: Vec2,
    /// Extent of the frame coordinates.
    pub uv_size: Vec2,
    /// Area.
    pub area: f32,
    bounds: Aabb,
}

/// Twice the signed area of (a, b, c): positive counter-clockwise.
#[inline]
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// Whether the closed segments ab and cd share a point.
fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    (o1 == 0.0 && on(a, b, c))
        || (o2 == 0.0 && on(a, b, d))
        || (o3 == 0.0 && on(c, d, a))
        || (o4 == 0.0 && on(c, d, b))
}

impl Polygon {
    /// The polygon of `vertices` in order, or why they make none.
    pub fn new(vertices: &[Vec3]) -> Result<Polygon, PolygonError> {
        let n = vertices.len();
        if !(3..=MAX_POLYGON_VERTICES).contains(&n) {
            return Err(PolygonError::VertexCount(n));
        }
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(PolygonError::NotFinite(i));
        }
        let v: Vec<DVec3> = vertices.iter().map(|p| p.as_dvec3()).collect();
        let lo = v.iter().fold(DVec3::INFINITY, |a, p| a.min(*p));
        let hi = v.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p));
        let size = (hi - lo).length();
        for i in 0..n {
            let j = (i + 1) % n;
            if (v[j] - v[i]).length() <= 1e-7 * size {
                return Err(PolygonError::Coincident(i, j));
            }
        }
        let centroid = v.iter().sum::<DVec3>() / n as f64;
        let newell: DVec3 = (0..n)
            .map(|i| (v[i] - centroid).cross(v[(i + 1) % n] - centroid))
            .sum();
        if newell.length() <= 1e-10 * size * size {
            return Err(PolygonError::NoArea);
        }
        let normal = newell.normalize();
        let tolerance = 1e-4 * size;
        for (i, p) in v.iter().enumerate() {
            let distance = (p - centroid).dot(normal).abs();
            if distance > tolerance {
                return Err(PolygonError::NotPlanar {
                    vertex: i,
                    distance: distance as f32,
                    tolerance: tolerance as f32,
                });
            }
        }
        let e = v[1] - v[0];
        let u_axis = (e - normal * e.dot(normal)).normalize();
        let v_axis = normal.cross(u_axis);
        let pts: Vec<DVec2> = v
            .iter()
            .map(|p| DVec2::new((p - v[0]).dot(u_axis), (p - v[0]).dot(v_axis)))
            .collect();
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            for j in i + 1..n {
                let (c, d) = (pts[j], pts[(j + 1) % n]);
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if adjacent {
                    // Sharing a vertex: they meet only there unless one folds back on the other.
                    let (shared, p, q) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                    if orient(shared, p, q) == 0.0 && (p - shared).dot(q - shared) > 0.0 {
                        return Err(PolygonError::SelfIntersecting(i, j));
                    }
                } else if segments_meet(a, b, c, d) {
                    return Err(PolygonError::SelfIntersecting(i, j));
                }
            }
        }
        let triangles = ear_clip(&pts).ok_or(PolygonError::NoArea)?;
        let p2: Vec<Vec2> = pts.iter().map(|p| p.as_vec2()).collect();
        let lo2 = p2.iter().fold(Vec2::INFINITY, |a, p| a.min(*p));
        let hi2 = p2.iter().fold(Vec2::NEG_INFINITY, |a, p| a.max(*p));
        Ok(Polygon {
            origin: vertices[0],
            normal: normal.as_vec3(),
            u_axis: u_axis.as_vec3(),
            v_axis: v_axis.as_vec3(),
            vertices: vertices.to_vec(),
            points: p2,
            triangles,
            uv_lo: lo2,
            uv_size: (hi2 - lo2).max(Vec2::splat(f32::MIN_POSITIVE)),
            area: (0.5 * newell.length()) as f32,
            bounds: vertices.iter().fold(Aabb::EMPTY, |b, p| b.grow(*p)),
        })
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The frame coordinates of `p` (projected onto the plane).
    #[inline]
    fn frame(&self, p: Vec3) -> Vec2 {
        let q = p - self.origin;
        Vec2::new(q.dot(self.u_axis), q.dot(self.v_axis))
    }

    /// Whether frame point `q` is inside: the even-odd rule (a ray along +u from `q`
    /// crosses the boundary an odd number of times).
    pub fn contains(&self, q: Vec2) -> bool {
        let pts = &self.points;
        let mut inside = false;
        let mut j = pts.len() - 1;
        for i in 0..pts.len() {
            let (a, b) = (pts[i], pts[j]);
            if (a.y > q.y) != (b.y > q.y) && q.x < (b.x - a.x) * (q.y - a.y) / (b.y - a.y) + a.x {
                inside = !inside;
            }
            j = i;
        }
        inside
    }

    /// Nearest hit inside the ray's range (either side).
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<f32> {
        let denom = self.normal.dot(ray.dir);
        if denom == 0.0 {
            return None;
        }
        let t = self.normal.dot(self.origin - ray.origin) / denom;
        if !(t > ray.t_min && t < ray.t_max) {
            return None;
        }
        self.contains(self.frame(ray.at(t))).then_some(t)
    }

    /// The surface at `p`: projected onto the plane; uv the frame coordinates scaled to
    /// [0, 1] over the vertices' extent.
    pub fn surface(&self, p: Vec3) -> LocalSurface {
        let q = self.frame(p);
        LocalSurface {
            p: self.origin + self.u_axis * q.x + self.v_axis * q.y,
            n: self.normal,
            uv: (q - self.uv_lo) / self.uv_size,
            dpdu: self.u_axis * self.uv_size.x,
            dpdv: self.v_axis * self.uv_size.y,
        }
    }

    /// The triangle of [`Polygon::triangles`] that holds `p` (the nearest one where
    /// rounding puts `p` in none).
    pub fn triangle_at(&self, p: Vec3) -> u32 {
        let q = self.frame(p).as_dvec2();
        let mut best = (f64::NEG_INFINITY, 0);
        for (k, t) in self.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| self.points[i as usize].as_dvec2());
            let worst = orient(a, b, q).min(orient(b, c, q)).min(orient(c, a, q));
            if worst >= 0.0 {
                return k as u32;
            }
            if worst > best.0 {
                best = (worst, k as u32);
            }
        }
        best.1
    }

    /// Triangle `k` of the triangulation in the world, counter-clockwise about the normal.
    pub fn world_triangle(&self, k: usize) -> [Vec3; 3] {
        self.triangles[k].map(|i| self.vertices[i as usize])
    }
}

/// Ear clipping of a simple counter-clockwise polygon; vertices on a straight run are
/// dropped first (the region is the same). `None` if no ear is found (rounding).
fn ear_clip(pts: &[DVec2]) -> Option<Vec<[u32; 3]>> {
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    let mut out = Vec::with_capacity(pts.len().saturating_sub(2));
    let mut guard = 0;
    while idx.len() > 3 {
        let m = idx.len();
        let straight = (0..m).find(|&k| {
            let (a, b, c) = (
                pts[idx[(k + m - 1) % m]],
                pts[idx[k]],
                pts[idx[(k + 1) % m]],
            );
            orient(a, b, c) == 0.0
        });
        if let Some(k) = straight {
            idx.remove(k);
            continue;
        }
        let ear = (0..m).find(|&k| {
            let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (pts[ia], pts[ib], pts[ic]);
            if orient(a, b, c) <= 0.0 {
                return false;
            }
            idx.iter().all(|&j| {
                j == ia
                    || j == ib
                    || j == ic
                    || orient(a, b, pts[j]) < 0.0
                    || orient(b, c, pts[j]) < 0.0
                    || orient(c, a, pts[j]) < 0.0
            })
        })?;
        out.push([
            idx[(ear + m - 1) % m] as u32,
            idx[ear] as u32,
            idx[(ear + 1) % m] as u32,
        ]);
        idx.remove(ear);
        guard += 1;
        if guard > 4 * pts.len() {
            return None;
        }
    }
    if orient(pts[idx[0]], pts[idx[1]], pts[idx[2]]) > 0.0 {
        out.push([idx[0] as u32, idx[1] as u32, idx[2] as u32]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An L-shaped (non-convex) hexagon in the plane z = 1, counter-clockwise from +z.
    fn ell() -> Polygon {
        let v = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)];
        Polygon::new(&v.map(|(x, y)| Vec3::new(x, y, 1.0))).unwrap()
    }

    #[test]
    fn non_convex_polygon_is_hit_inside_only() {
        let p = ell();
        assert!((p.normal - Vec3::Z).length() < 1e-6);
        assert!((p.area - 3.0).abs() < 1e-6);
        let down = |x: f32, y: f32| Ray::new(Vec3::new(x, y, 5.0), -Vec3::Z);
        assert_eq!(p.intersect(&down(0.5, 1.5)), Some(4.0));
        assert_eq!(p.intersect(&down(1.5, 0.5)), Some(4.0));
        assert_eq!(p.intersect(&down(1.5, 1.5)), None, "the notch");
        assert_eq!(p.intersect(&down(2.5, 0.5)), None);
        // The triangulation covers the same region, area for area.
        let tri_area: f32 = (0..p.triangles.len())
            .map(|k| {
                let [a, b, c] = p.world_triangle(k);
                let n = (b - a).cross(c - a);
                assert!(n.z > 0.0, "counter-clockwise about the normal");
                0.5 * n.length()
            })
            .sum();
        assert!((tri_area - 3.0).abs() < 1e-5);
        let s = p.surface(Vec3::new(0.5, 1.5, 1.0));
        assert!((s.uv - Vec2::new(0.25, 0.75)).length() < 1e-6);
        assert_eq!(p.triangle_at(Vec3::new(1.5, 0.5, 1.0)) as usize, {
            (0..p.triangles.len())
                .find(|&k| {
                    let [a, b, c] = p.world_triangle(k);
                    let q = Vec3::new(1.5, 0.5, 1.0);
                    (b - a).cross(q - a).z >= 0.0
                        && (c - b).cross(q - b).z >= 0.0
                        && (a - c).cross(q - c).z >= 0.0
                })
                .unwrap()
        });
    }

    #[test]
    fn bad_polygons_are_refused_with_the_reason() {
        let v = |pts: &[(f32, f32, f32)]| {
            Polygon::new(
                &pts.iter()
                    .map(|&(x, y, z)| Vec3::new(x, y, z))
                    .collect::<Vec<_>>(),
            )
        };
        assert_eq!(
            v(&[(0., 0., 0.), (1., 0., 0.)]),
            Err(PolygonError::VertexCount(2))
        );
        assert_eq!(
            v(&[(0., 0., 0.), (1., 0., 0.), (2., 0., 0.)]),
            Err(PolygonError::NoArea)
        );
        assert_eq!(
            v(&[(0., 0., 0.), (1., 0., 0.), (1., 0., 0.), (0., 1., 0.)]),
            Err(PolygonError::Coincident(1, 2))
        );
        assert!(matches!(
            v(&[(0., 0., 0.), (1., 0., 0.), (1., 1., 0.3), (0., 1., 0.)]),
            Err(PolygonError::NotPlanar { .. })
        ));
        // Edges 1 and 3 cross (a symmetric bow tie would have no area at all).
        assert!(matches!(
            v(&[(0., 0., 0.), (2., 0., 0.), (0., 1., 0.), (1., 1., 0.)]),
            Err(PolygonError::SelfIntersecting(..))
        ));
        // Clockwise is fine: the normal flips.
        let cw = v(&[(0., 0., 0.), (0., 1., 0.), (1., 1., 0.), (1., 0., 0.)]).unwrap();
        assert!((cw.normal + Vec3::Z).length() < 1e-6);
    }
}
