//! The analytic primitives besides whole spheres (cylinders, cones, boxes, disks, partial
//! spheres) as one placed shape: an object-space primitive and its transform to the world. Rays are taken to object
//! space (the direction not renormalised, so t keeps its meaning), normals come back by the
//! inverse transpose, and sampling by area in the world follows from uniform sampling in
//! object space and the transform's area scale at each normal.

use super::{Cone, Cuboid, Cylinder, Disk, PartialSphere};
use crate::math::{Aabb, Mat3, Ray, Transform, Vec2, Vec3};
use std::f32::consts::TAU;

/// A surface point in the primitive's own space with its frame and texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalSurface {
    /// The point, on the surface.
    pub p: Vec3,
    /// Unit outward normal (the emitting side of disks).
    pub n: Vec3,
    /// Texture coordinates.
    pub uv: Vec2,
    /// dp/du.
    pub dpdu: Vec3,
    /// dp/dv.
    pub dpdv: Vec3,
}

/// `(u, cos phi, sin phi)` of the azimuth `phi = atan2(-z, x)` about +y (counter-clockwise
/// seen from +y, from +x), `u = phi / 2 pi` in [0, 1).
#[inline]
pub(super) fn azimuth(x: f32, z: f32) -> (f32, f32, f32) {
    let rho = (x * x + z * z).sqrt();
    let (c, s) = if rho > 0.0 {
        (x / rho, -z / rho)
    } else {
        (1.0, 0.0)
    };
    let phi = s.atan2(c);
    let u = if phi < 0.0 {
        phi / TAU + 1.0
    } else {
        phi / TAU
    };
    (if u >= 1.0 { 0.0 } else { u }, c, s)
}

/// The smaller root of `a t^2 + 2 b t + c = 0` (f64, without the cancellation of the
/// textbook formula) inside the ray's range that `accept` takes.
#[inline]
pub(super) fn nearest_quadratic_root(
    a: f64,
    b: f64,
    c: f64,
    ray: &Ray,
    accept: impl Fn(f32) -> bool,
) -> Option<f32> {
    let ok = |t: f64| {
        let t = t as f32;
        (t > ray.t_min && t < ray.t_max && accept(t)).then_some(t)
    };
    if a == 0.0 {
        return if b == 0.0 { None } else { ok(-c / (2.0 * b)) };
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let q = -(b + disc.sqrt().copysign(b));
    let (t0, t1) = if q == 0.0 {
        (0.0, 0.0)
    } else {
        let (x, y) = (q / a, c / q);
        if x <= y {
            (x, y)
        } else {
            (y, x)
        }
    };
    ok(t0).or_else(|| ok(t1))
}

/// The object-space shape of a [`Primitive`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Geom {
    /// A cylinder (`cylinder`).
    Cylinder(Cylinder),
    /// A cone (`cone`).
    Cone(Cone),
    /// An axis-aligned box (`box`).
    Cuboid(Cuboid),
    /// A disk (`disk`).
    Disk(Disk),
    /// A sphere clipped by height and azimuth (pbrt's `zmin`, `zmax`, `phimax`).
    PartialSphere(PartialSphere),
}

/// Most parts a primitive has (a box's six faces): hits name their part as their primitive
/// index.
pub const MAX_PARTS: usize = 6;

impl Geom {
    /// Name for reports and messages.
    pub fn name(&self) -> &'static str {
        match self {
            Geom::Cylinder(_) => "cylinder",
            Geom::Cone(_) => "cone",
            Geom::Cuboid(_) => "box",
            Geom::Disk(_) => "disk",
            Geom::PartialSphere(_) => "partial sphere",
        }
    }

    #[inline]
    fn intersect(&self, ray: &Ray) -> Option<(f32, u32)> {
        match self {
            Geom::Cylinder(c) => c.intersect(ray),
            Geom::Cone(c) => c.intersect(ray),
            Geom::Cuboid(b) => b.intersect(ray),
            Geom::Disk(d) => d.intersect(ray).map(|t| (t, 0)),
            Geom::PartialSphere(s) => s.intersect(ray).map(|t| (t, 0)),
        }
    }

    fn bounds(&self) -> Aabb {
        match self {
            Geom::Cylinder(c) => c.bounds(),
            Geom::Cone(c) => c.bounds(),
            Geom::Cuboid(b) => b.bounds(),
            Geom::Disk(d) => d.bounds(),
            Geom::PartialSphere(s) => s.bounds(),
        }
    }

    fn surface(&self, p: Vec3, part: u32) -> LocalSurface {
        match self {
            Geom::Cylinder(c) => c.surface(p, part),
            Geom::Cone(c) => c.surface(p, part),
            Geom::Cuboid(b) => b.surface(p, part),
            Geom::Disk(d) => d.surface(p),
            Geom::PartialSphere(s) => s.surface(p),
        }
    }

    /// Object-space area of each part (unused parts 0).
    pub fn part_areas(&self) -> [f32; MAX_PARTS] {
        let mut a = [0.0; MAX_PARTS];
        match self {
            Geom::Cylinder(c) => a[..3].copy_from_slice(&c.part_areas()),
            Geom::Cone(c) => a[..2].copy_from_slice(&c.part_areas()),
            Geom::Cuboid(b) => a = b.part_areas(),
            Geom::Disk(d) => a[0] = d.area(),
            Geom::PartialSphere(s) => a[0] = s.area(),
        }
        a
    }

    fn sample_part(&self, part: u32, u: Vec2) -> (Vec3, Vec3) {
        match self {
            Geom::Cylinder(c) => c.sample_part(part, u),
            Geom::Cone(c) => c.sample_part(part, u),
            Geom::Cuboid(b) => b.sample_part(part, u),
            Geom::Disk(d) => d.sample(u),
            Geom::PartialSphere(s) => s.sample(u),
        }
    }

    /// A point uniform over the whole surface by object-space area, from `u` in [0, 1)^2,
    /// with its outward normal: the part chosen in proportion to its area by `u.x`, which is
    /// then stretched back to [0, 1).
    pub fn sample(&self, u: Vec2) -> (Vec3, Vec3) {
        let areas = self.part_areas();
        let total: f32 = areas.iter().sum();
        let mut lo = 0.0;
        let mut part = 0;
        let mut width = areas[0];
        let target = u.x * total;
        let mut acc = 0.0;
        for (k, &a) in areas.iter().enumerate() {
            if a > 0.0 {
                (part, width, lo) = (k, a, acc);
                if target < acc + a {
                    break;
                }
                acc += a;
            }
        }
        let ux = ((target - lo) / width).clamp(0.0, 1.0 - f32::EPSILON / 2.0);
        self.sample_part(part as u32, Vec2::new(ux, u.y))
    }
}

/// An object-space primitive placed in the world by `to_world`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    /// The shape in its own space.
    pub geom: Geom,
    /// Object to world.
    pub to_world: Transform,
}

/// A surface point of a primitive in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimitiveSurface {
    /// The point.
    pub p: Vec3,
    /// Unit normal (outward; a disk's own side).
    pub n: Vec3,
    /// Texture coordinates.
    pub uv: Vec2,
    /// dp/du in the world.
    pub dpdu: Vec3,
    /// dp/dv in the world.
    pub dpdv: Vec3,
}

impl Primitive {
    #[inline]
    fn object_ray(&self, ray: &Ray) -> Ray {
        Ray {
            origin: self.to_world.inv_point(ray.origin),
            dir: self.to_world.inv_vector(ray.dir),
            ..*ray
        }
    }

    /// Nearest hit inside the ray's range and the part it is on (a box's face, a cylinder's
    /// side or cap: see each shape).
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<(f32, u32)> {
        self.geom.intersect(&self.object_ray(ray))
    }

    /// World bounds: the object-space box's corners transformed.
    pub fn bounds(&self) -> Aabb {
        let b = self.geom.bounds();
        (0..8).fold(Aabb::EMPTY, |acc, i| {
            let c = Vec3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
            );
            acc.grow(self.to_world.point(c))
        })
    }

    /// The surface where `ray` meets part `part` at `t`.
    #[inline]
    pub fn surface(&self, ray: &Ray, t: f32, part: u32) -> PrimitiveSurface {
        let s = self.geom.surface(self.object_ray(ray).at(t), part);
        PrimitiveSurface {
            p: self.to_world.point(s.p),
            n: self.to_world.normal(s.n).normalize(),
            uv: s.uv,
            dpdu: self.to_world.vector(s.dpdu),
            dpdv: self.to_world.vector(s.dpdv),
        }
    }

    /// A point uniform by object-space area (uniform by world area under a similarity),
    /// with its unit world normal.
    pub fn sample_area(&self, u: Vec2) -> (Vec3, Vec3) {
        let (p, n) = self.geom.sample(u);
        (self.to_world.point(p), self.to_world.normal(n).normalize())
    }

    /// Inverse of the density per unit world area of [`Primitive::sample_area`] at a point
    /// with unit world normal `n`: `A_object |det M| / |M^T n|`, since an affine map scales
    /// area elements of object normal `n_o` by `|det M| |M^-T n_o|`.
    pub fn inverse_area_density(&self, n: Vec3) -> f32 {
        let m = Mat3::from_mat4(self.to_world.matrix());
        let area: f32 = self.geom.part_areas().iter().sum();
        area * m.determinant().abs() / (m.transpose() * n).length()
    }

    /// World area: exact under a similarity and for flat parts (box faces, caps, disks:
    /// the area scale is constant on a plane), else by quadrature of the area scale over the
    /// curved side (64 x 64 stratified points).
    pub fn area(&self) -> f32 {
        let areas = self.geom.part_areas();
        if let Some(s) = self.to_world.uniform_scale() {
            return areas.iter().sum::<f32>() * s * s;
        }
        let m = Mat3::from_mat4(self.to_world.matrix());
        let det = m.determinant().abs() as f64;
        let normal = Mat3::from_mat4(self.to_world.inverse().matrix()).transpose();
        // |det M| |M^-T n_o|: how much the map stretches area at object normal n_o.
        let scale = |n: Vec3| det * (normal * n).length() as f64;
        let mut total = 0.0f64;
        for (part, &a) in areas.iter().enumerate() {
            if a <= 0.0 {
                continue;
            }
            let curved = matches!(self.geom, Geom::PartialSphere(_))
                || matches!(self.geom, Geom::Cylinder(_) | Geom::Cone(_))
                    && part == super::cylinder::SIDE as usize;
            if !curved {
                let (_, n) = self.geom.sample_part(part as u32, Vec2::splat(0.5));
                total += a as f64 * scale(n);
                continue;
            }
            let k = 64;
            let mut sum = 0.0;
            for i in 0..k {
                for j in 0..k {
                    let u = Vec2::new((i as f32 + 0.5) / k as f32, (j as f32 + 0.5) / k as f32);
                    sum += scale(self.geom.sample_part(part as u32, u).1);
                }
            }
            total += a as f64 * sum / (k * k) as f64;
        }
        total as f32
    }

    /// Curvature for ray cones at a hit on `part`: 1 / radius on curved sides and partial
    /// spheres (scaled by the transform's mean scale), 0 on flat parts.
    pub fn curvature(&self, part: u32) -> f32 {
        let radius = match self.geom {
            Geom::Cylinder(c) if part == super::cylinder::SIDE => c.radius,
            Geom::Cone(c) if part == super::cylinder::SIDE => c.radius,
            Geom::PartialSphere(s) => s.radius,
            _ => return 0.0,
        };
        let m = Mat3::from_mat4(self.to_world.matrix());
        1.0 / (radius * m.determinant().abs().cbrt())
    }
}
