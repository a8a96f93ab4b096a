//! The built, immutable scene and the builder that is the only way to make one.

mod builder;
mod settings;

pub use builder::{BuildError, SceneBuilder};
pub use settings::{ImportanceSampling, IntegratorKind, NextEventEstimation, RenderSettings};

use crate::accel::Bvh;
use crate::camera::PinholeCamera;
use crate::geometry::{Ellipsoid, Hit, PrimRef, Sphere, Triangle, TriangleRay};
use crate::light::Light;
use crate::material::Material;
use crate::math::{Aabb, Ray, Vec3};

/// What shading needs to know about the nearest hit.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceInteraction {
    /// Hit point, on the surface.
    pub p: Vec3,
    /// Unit geometric normal (outward for spheres, counter-clockwise side for triangles).
    pub ng: Vec3,
    /// Unit shading normal (interpolated vertex normals where given), on the side of `ng`.
    pub ns: Vec3,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// A scene ready to render: geometry with its acceleration structure, lights, camera and
/// settings. Immutable and `Sync`, shared by all render threads.
#[derive(Debug)]
pub struct Scene {
    /// The camera.
    pub camera: PinholeCamera,
    /// Settings from the scene file.
    pub settings: RenderSettings,
    /// Lights in world space.
    pub lights: Vec<Light>,
    /// Materials, indexed by primitive.
    pub materials: Vec<Material>,
    pub(crate) prims: Vec<PrimRef>,
    pub(crate) prim_material: Vec<u32>,
    pub(crate) triangles: Vec<Triangle>,
    /// Per triangle: index into `vertex_normals`, or `u32::MAX` for a flat triangle.
    pub(crate) triangle_normals: Vec<u32>,
    pub(crate) vertex_normals: Vec<[Vec3; 3]>,
    pub(crate) spheres: Vec<Sphere>,
    pub(crate) ellipsoids: Vec<Ellipsoid>,
    pub(crate) bvh: Bvh,
}

/// Primitive counts for reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PrimitiveCounts {
    /// Triangles (after skipping degenerate ones).
    pub triangles: usize,
    /// Triangles with interpolated vertex normals.
    pub smooth_triangles: usize,
    /// Spheres under similarity transforms.
    pub spheres: usize,
    /// Spheres under general affine transforms.
    pub ellipsoids: usize,
}

impl Scene {
    /// Nearest hit along `ray` within its range.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let tri_ray = TriangleRay::new(ray);
        self.bvh
            .closest(ray, |p, t_max| self.intersect_prim(p, ray, &tri_ray, t_max))
            .map(|(prim, t, (u, v))| Hit { t, prim, u, v })
    }

    /// True when anything blocks `ray` within its range (any-hit: stops at the first).
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        let tri_ray = TriangleRay::new(ray);
        self.bvh.any(ray, |p, t_max| {
            self.intersect_prim(p, ray, &tri_ray, t_max).is_some()
        })
    }

    #[inline]
    fn intersect_prim(
        &self,
        prim: u32,
        ray: &Ray,
        tri_ray: &TriangleRay,
        t_max: f32,
    ) -> Option<(f32, (f32, f32))> {
        match self.prims[prim as usize] {
            PrimRef::Triangle(i) => self.triangles[i as usize]
                .intersect(tri_ray, ray.t_min, t_max)
                .map(|(t, u, v)| (t, (u, v))),
            PrimRef::Sphere(i) => self.spheres[i as usize]
                .intersect(&Ray { t_max, ..*ray })
                .map(|t| (t, (0.0, 0.0))),
            PrimRef::Ellipsoid(i) => self.ellipsoids[i as usize]
                .intersect(&Ray { t_max, ..*ray })
                .map(|t| (t, (0.0, 0.0))),
        }
    }

    /// Surface point, normals and material of a hit returned by [`Scene::intersect`].
    pub fn surface(&self, ray: &Ray, hit: &Hit) -> SurfaceInteraction {
        let material = self.prim_material[hit.prim as usize];
        let (p, ng, ns) = match self.prims[hit.prim as usize] {
            PrimRef::Triangle(i) => {
                let tri = &self.triangles[i as usize];
                let w0 = 1.0 - hit.u - hit.v;
                let p = tri.p[0] * w0 + tri.p[1] * hit.u + tri.p[2] * hit.v;
                let ng = tri.normal().normalize();
                let ns = match self.triangle_normals[i as usize] {
                    u32::MAX => ng,
                    k => {
                        let n = &self.vertex_normals[k as usize];
                        let s = n[0] * w0 + n[1] * hit.u + n[2] * hit.v;
                        // Interpolated normals can cancel out; fall back to the face.
                        let s = s.try_normalize().unwrap_or(ng);
                        if s.dot(ng) < 0.0 {
                            -s
                        } else {
                            s
                        }
                    }
                };
                (p, ng, ns)
            }
            PrimRef::Sphere(i) => {
                let (p, n) = self.spheres[i as usize].surface(ray, hit.t);
                (p, n, n)
            }
            PrimRef::Ellipsoid(i) => {
                let (p, n) = self.ellipsoids[i as usize].surface(ray, hit.t);
                (p, n, n)
            }
        };
        SurfaceInteraction {
            p,
            ng,
            ns,
            material,
        }
    }

    /// Bounds of all geometry.
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// How many primitives of each kind the scene holds.
    pub fn counts(&self) -> PrimitiveCounts {
        PrimitiveCounts {
            triangles: self.triangles.len(),
            smooth_triangles: self
                .triangle_normals
                .iter()
                .filter(|&&k| k != u32::MAX)
                .count(),
            spheres: self.spheres.len(),
            ellipsoids: self.ellipsoids.len(),
        }
    }

    /// Total number of primitives.
    pub fn primitive_count(&self) -> usize {
        self.prims.len()
    }

    /// Number of BVH nodes (for reports).
    pub fn bvh_node_count(&self) -> usize {
        self.bvh.nodes.len()
    }
}
