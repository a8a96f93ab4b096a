//! What the top level of the two-level structure holds: objects, each an analytic shape or an
//! instance of a shared mesh under a transform ("a traffic jam of cars": one mesh stored once,
//! drawn many times).

use crate::accel::AccelKind;
use crate::geometry::{Ellipsoid, Hit, MeshAccel, Polygon, Primitive, Sphere, TriangleMesh};
use crate::light::Emitter;
use crate::math::{Aabb, Ray, Transform};
use std::sync::OnceLock;

/// A mesh shared by any number of instances, with its acceleration structure built on first
/// use (lazy geometry creation) unless the scene asks for it up front.
#[derive(Debug)]
pub struct SharedMesh {
    /// The triangles, in the mesh's own space.
    pub mesh: TriangleMesh,
    /// Per triangle: a scene material index, or `u32::MAX` for the instance's material.
    pub triangle_material: Vec<u32>,
    /// Name for reports (file name, or "scene triangles").
    pub name: String,
    /// The scene file's own triangles (`tri` lines, placed once in world space), not a mesh
    /// that `mesh` lines instance.
    pub scene_triangles: bool,
    kind: AccelKind,
    accel: OnceLock<MeshAccel>,
    bounds: Aabb,
}

impl SharedMesh {
    /// Marks the mesh as the scene file's own triangles (see [`SharedMesh::scene_triangles`]).
    pub fn of_scene_triangles(mut self) -> Self {
        self.scene_triangles = true;
        self
    }

    /// Wraps a mesh; its structure (of `kind`) is built on first use. The arrays give back
    /// what they grew beyond their length while the mesh was read (up to half of a large
    /// file's vertex data).
    pub fn new(
        mut mesh: TriangleMesh,
        mut triangle_material: Vec<u32>,
        name: String,
        kind: AccelKind,
    ) -> Self {
        mesh.shrink_to_fit();
        triangle_material.shrink_to_fit();
        let bounds = mesh.bounds();
        SharedMesh {
            mesh,
            triangle_material,
            name,
            scene_triangles: false,
            kind,
            accel: OnceLock::new(),
            bounds,
        }
    }

    /// The acceleration structure, building it if this is the first use.
    #[inline]
    pub fn accel(&self) -> &MeshAccel {
        self.accel
            .get_or_init(|| MeshAccel::build(&self.mesh, self.kind))
    }

    /// The material of triangle `prim`: its own, or `instance` (the instance's) if it has
    /// none.
    #[inline]
    pub fn material_of(&self, prim: u32, instance: u32) -> u32 {
        match self.triangle_material.get(prim as usize) {
            Some(&k) if k != u32::MAX => k,
            _ => instance,
        }
    }

    /// True once the structure exists.
    pub fn is_built(&self) -> bool {
        self.accel.get().is_some()
    }

    /// Bounds in mesh space.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}

/// The shape of an object.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// A world-space sphere.
    Sphere(Sphere),
    /// A sphere under an affine transform.
    Ellipsoid(Ellipsoid),
    /// A cylinder, cone, box or disk under an affine transform; a hit's primitive index is
    /// its part (side, cap, face).
    Primitive(Primitive),
    /// A planar polygon, `polygons[index]` of the scene (in world space).
    Polygon(u32),
    /// A parallelogram light, `emitters[index]` of the scene (visible to camera rays).
    Emitter(u32),
    /// Instance of `meshes[mesh]`; `to_world` is `None` for meshes already in world space.
    Mesh {
        /// Index into the scene's meshes.
        mesh: u32,
        /// Mesh to world.
        to_world: Option<Transform>,
    },
}

/// One item of the top-level structure.
#[derive(Clone, Copy, Debug)]
pub struct Object {
    /// Geometry (where it is at shutter open, for moving objects).
    pub shape: Shape,
    /// Material for analytic shapes and for mesh triangles without their own.
    pub material: u32,
    /// Index into the scene's motions, or [`Object::STATIC`].
    pub motion: u32,
}

/// The ray in an instance's space: t keeps its meaning because the direction is not
/// renormalised.
#[inline]
pub fn to_object_space(ray: &Ray, to_world: &Transform, t_max: f32) -> Ray {
    Ray {
        origin: to_world.inv_point(ray.origin),
        dir: to_world.inv_vector(ray.dir),
        t_min: ray.t_min,
        t_max,
        time: ray.time,
    }
}

impl Object {
    /// The `motion` of an object that does not move.
    pub const STATIC: u32 = u32::MAX;

    /// A static object.
    pub fn new(shape: Shape, material: u32) -> Self {
        Object {
            shape,
            material,
            motion: Object::STATIC,
        }
    }

    /// World-space bounds (at shutter open, for moving objects).
    pub fn bounds(
        &self,
        meshes: &[SharedMesh],
        emitters: &[Emitter],
        polygons: &[Polygon],
    ) -> Aabb {
        match &self.shape {
            Shape::Primitive(p) => p.bounds(),
            Shape::Polygon(i) => polygons[*i as usize].bounds(),
            Shape::Emitter(i) => {
                let (v, n) = emitters[*i as usize].vertices();
                v[..n].iter().fold(Aabb::EMPTY, |b, p| b.grow(*p))
            }
            Shape::Sphere(s) => s.bounds(),
            Shape::Ellipsoid(e) => e.bounds(),
            Shape::Mesh { mesh, to_world } => {
                let b = meshes[*mesh as usize].bounds();
                match to_world {
                    None => b,
                    Some(t) => transform_bounds(&b, t),
                }
            }
        }
    }

    /// Nearest hit within `t_max`: (t, hit with the primitive index within the object).
    #[inline(always)]
    pub fn intersect(
        &self,
        meshes: &[SharedMesh],
        emitters: &[Emitter],
        polygons: &[Polygon],
        ray: &Ray,
        t_max: f32,
    ) -> Option<Hit> {
        let r = Ray { t_max, ..*ray };
        match &self.shape {
            Shape::Primitive(p) => p.intersect(&r).map(|(t, part)| Hit {
                t,
                prim: part,
                u: 0.0,
                v: 0.0,
            }),
            Shape::Polygon(i) => polygons[*i as usize].intersect(&r).map(|t| Hit {
                t,
                prim: 0,
                u: 0.0,
                v: 0.0,
            }),
            Shape::Emitter(i) => emitters[*i as usize].intersect(&r).map(|t| Hit {
                t,
                prim: 0,
                u: 0.0,
                v: 0.0,
            }),
            Shape::Sphere(s) => s.intersect(&r).map(|t| Hit {
                t,
                prim: 0,
                u: 0.0,
                v: 0.0,
            }),
            Shape::Ellipsoid(e) => e.intersect(&r).map(|t| Hit {
                t,
                prim: 0,
                u: 0.0,
                v: 0.0,
            }),
            Shape::Mesh { mesh, to_world } => {
                let m = &meshes[*mesh as usize];
                match to_world {
                    None => m.accel().intersect(&m.mesh, &r),
                    Some(t) => m
                        .accel()
                        .intersect(&m.mesh, &to_object_space(ray, t, t_max)),
                }
            }
        }
    }

    /// Some primitive of the object that blocks the ray before `ray.t_max`.
    #[inline(always)]
    pub fn occluder(
        &self,
        meshes: &[SharedMesh],
        emitters: &[Emitter],
        polygons: &[Polygon],
        ray: &Ray,
    ) -> Option<u32> {
        match &self.shape {
            Shape::Primitive(p) => p.intersect(ray).map(|h| h.1),
            Shape::Polygon(i) => polygons[*i as usize].intersect(ray).map(|_| 0),
            Shape::Emitter(i) => emitters[*i as usize].intersect(ray).map(|_| 0),
            Shape::Sphere(s) => s.intersect(ray).map(|_| 0),
            Shape::Ellipsoid(e) => e.intersect(ray).map(|_| 0),
            Shape::Mesh { mesh, to_world } => {
                let m = &meshes[*mesh as usize];
                match to_world {
                    None => m.accel().occluder(&m.mesh, ray),
                    Some(t) => m
                        .accel()
                        .occluder(&m.mesh, &to_object_space(ray, t, ray.t_max)),
                }
            }
        }
    }

    /// True when primitive `prim` of the object blocks the ray: the shadow cache's quick test.
    #[inline]
    pub fn prim_occludes(
        &self,
        meshes: &[SharedMesh],
        emitters: &[Emitter],
        polygons: &[Polygon],
        ray: &Ray,
        prim: u32,
    ) -> bool {
        match &self.shape {
            Shape::Mesh { mesh, to_world } => {
                let m = &meshes[*mesh as usize];
                let local = match to_world {
                    None => *ray,
                    Some(t) => to_object_space(ray, t, ray.t_max),
                };
                let pre = crate::geometry::TriangleRay::new(&local);
                m.mesh
                    .triangle(prim)
                    .intersect(&pre, local.t_min, local.t_max)
                    .is_some()
            }
            _ => self.occluder(meshes, emitters, polygons, ray).is_some(),
        }
    }
}

/// Bounds of a transformed box: its eight corners transformed.
pub fn transform_bounds(b: &Aabb, t: &Transform) -> Aabb {
    let mut out = Aabb::EMPTY;
    for i in 0..8 {
        let c = glam::Vec3::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        );
        out = out.grow(t.point(c));
    }
    out
}
