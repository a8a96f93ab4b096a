//! The built, immutable scene and the builder that is the only way to make one.
//!
//! Two levels: the scene's objects (spheres, ellipsoids, mesh instances) under one top-level
//! structure, and each shared mesh under its own, built on first use.

mod appearance;
mod bake;
mod batch;
mod batch_lanes;
mod builder;
mod emission_maps;
mod emitter_choice;
mod emitters;
mod light_split;
mod object;
mod primitives;
mod punctual;
mod settings;
#[cfg(test)]
pub(crate) mod test_scenes;
mod texturing;
mod transparency;
mod view;

pub use batch::BatchTriangle;
pub use builder::{BuildError, SceneBuilder};
pub use emission_maps::{EmissionMap, EmissionUv};
pub use light_split::{LightChoice, LightSplit};
use object::to_object_space;
pub use object::{Object, Shape, SharedMesh};
pub use settings::{
    ImportanceSampling, IntegratorKind, LightSelection, NextEventEstimation, RenderSettings,
};
pub use texturing::{sphere_uv, TexturePoint};
pub use transparency::MAX_SEE_THROUGH;

use crate::accel::Accelerator;
use crate::camera::Camera;
use crate::light::{Emitter, Light};
use crate::material::Material;
use crate::math::{Aabb, Ray, Vec3};
use crate::texture::RayCone;

/// The nearest hit in a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneHit {
    /// Ray parameter.
    pub t: f32,
    /// Index into the scene's objects.
    pub object: u32,
    /// Primitive within the object (triangle of a mesh; 0 for analytic shapes).
    pub prim: u32,
    /// Barycentric coordinate of the second vertex (triangles).
    pub u: f32,
    /// Barycentric coordinate of the third vertex (triangles).
    pub v: f32,
}

impl SceneHit {
    /// The hit `h` on object `object`.
    #[inline]
    fn on(object: u32, h: crate::geometry::Hit) -> Self {
        SceneHit {
            t: h.t,
            object,
            prim: h.prim,
            u: h.u,
            v: h.v,
        }
    }
}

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
    /// The emitter this surface belongs to, if it is one (quad lights, emissive triangles).
    pub emitter: Option<u32>,
}

/// A scene ready to render: geometry with its acceleration structures, lights, camera and
/// settings. Immutable and `Sync`, shared by all render threads.
#[derive(Debug)]
pub struct Scene {
    /// The camera.
    pub camera: Camera,
    /// Sampling of the pixel filter.
    pub filter: crate::sampling::FilterSampler,
    /// Settings from the scene file.
    pub settings: RenderSettings,
    /// Lights in world space.
    pub lights: Vec<Light>,
    /// Materials referenced by objects and triangles.
    pub materials: Vec<Material>,
    /// Meshes shared by instances.
    pub meshes: Vec<SharedMesh>,
    /// Top-level items.
    pub objects: Vec<Object>,
    /// Planar polygons (`polygon`), referenced by [`Shape::Polygon`].
    pub polygons: Vec<crate::geometry::Polygon>,
    /// Area emitters (quad lights, emissive triangles and spheres) for the Monte Carlo
    /// integrators.
    pub emitters: Vec<Emitter>,
    /// The static world-space mesh with the most triangles (4 or more), whose share of a
    /// batch query is walked as a batch ([`Scene::intersect_batch`]).
    batch_object: Option<u32>,
    /// With a batch object, the other objects where the lanes can test them (a few static
    /// spheres and quad lights).
    batch_others: Option<batch_lanes::LaneObjects>,
    /// Per object, the index in `emitters` of each primitive (`u32::MAX`: not an emitter);
    /// empty for objects without emissive primitives.
    object_emitters: Vec<Vec<u32>>,
    /// The emission maps of textured emitters ([`Emitter::texture`]).
    pub emission_maps: Vec<EmissionMap>,
    /// Cumulative power of `emitters`, for choosing one in proportion to its power.
    emitter_cdf: Vec<f32>,
    /// Under `lightselection bvh`, the tree that chooses lights per shading point.
    light_bvh: Option<crate::light::bvh::LightBvh>,
    /// Every emitter is planar and of constant radiance (what the lanes sample).
    emitters_planar: bool,
    /// The emitters' sampling data for the path tracer's lanes.
    planar_emitters: crate::light::planar::PlanarEmitters,
    /// Per material, [`Material::is_lambertian`] (one load where the path tracer's lanes
    /// ask it per hit, instead of the material's fields').
    lambertian: Vec<bool>,
    /// How moving objects move (indexed by [`Object::motion`]).
    pub motions: Vec<crate::math::Motion>,
    top: Accelerator,
    /// Meshes placed once that were merged into the world-space triangles (`bake.rs`).
    merged_placements: usize,
    /// Textures that materials bind ([`crate::material::TextureSlot::texture`]).
    pub textures: Vec<crate::texture::Texture>,
    /// Bytes of decoded texture images (each file once).
    texture_bytes: usize,
    /// Per material, [`Material::is_textured`].
    textured: Vec<bool>,
    /// Some material is textured.
    textured_any: bool,
    /// Some material binds a texture at the second texture-coordinate set
    /// ([`crate::material::MaterialMaps::reads_uv_set1`]).
    uv_set1_any: bool,
    /// Per material, [`Material::may_be_transparent`].
    see_through: Vec<bool>,
    /// Some material may let rays through (`transparency.rs`).
    see_through_any: bool,
    /// Some material is a thin pane ([`Material::is_thin_pane`]).
    panes_any: bool,
    /// Light from infinitely far away in every direction (`envmap`, `envcolor`).
    pub environment: Option<crate::light::EnvironmentLight>,
    /// Whether camera rays that miss see the environment.
    pub environment_visible: bool,
    /// How next event estimation divides its samples among the kinds of light
    /// ([`Scene::light_split`]).
    light_split: LightSplit,
    /// The punctual lights among `lights`, and how they are chosen.
    punctual: punctual::PunctualLights,
    /// The ray cone of a camera ray at its origin ([`Camera::pixel_cone`]; width and spread 0
    /// with `mipmap off`).
    camera_cone: RayCone,
}

/// Primitive counts for reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PrimitiveCounts {
    /// Triangles stored (each shared mesh once).
    pub triangles: usize,
    /// Triangles drawn (counting every instance).
    pub instanced_triangles: usize,
    /// Triangles with interpolated vertex normals (stored).
    pub smooth_triangles: usize,
    /// Spheres under similarity transforms.
    pub spheres: usize,
    /// Spheres under general affine transforms.
    pub ellipsoids: usize,
    /// Cylinders (`cylinder`).
    pub cylinders: usize,
    /// Cones (`cone`).
    pub cones: usize,
    /// Boxes (`box`).
    pub boxes: usize,
    /// Disks (`disk`).
    pub disks: usize,
    /// Spheres clipped by height or azimuth (pbrt's `zmin`, `zmax`, `phimax`).
    pub partial_spheres: usize,
    /// Planar polygons (`polygon`).
    pub polygons: usize,
    /// Mesh instances.
    pub instances: usize,
    /// Meshes placed once, merged into the world-space triangles when the scene was built
    /// (not counted in `instances`).
    pub merged: usize,
}

impl Scene {
    /// Nearest hit along `ray` within its range (past the surfaces that let it through:
    /// `transparency.rs`).
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<SceneHit> {
        let hit = self.intersect_opaque(ray);
        if !self.see_through_any {
            return hit;
        }
        self.through_see_through(ray, hit, |r| self.intersect_opaque(r))
    }

    /// Nearest hit along `ray` within its range, every surface taken as opaque.
    #[inline]
    fn intersect_opaque(&self, ray: &Ray) -> Option<SceneHit> {
        if self.objects.len() == 1 {
            // One object (a single mesh, say): its own structure answers, no top level.
            return self
                .object_hit(0, ray, ray.t_max)
                .filter(|h| h.t < ray.t_max)
                .map(|h| SceneHit::on(0, h));
        }
        self.intersect_skipping(ray, None)
    }

    /// Nearest hit along `ray` through the top level, on any object but `skip`.
    #[inline]
    fn intersect_skipping(&self, ray: &Ray, skip: Option<u32>) -> Option<SceneHit> {
        self.top
            .closest(ray, |o, t_max| {
                if Some(o) == skip {
                    return None;
                }
                self.object_hit(o, ray, t_max).map(|h| (h.t, h))
            })
            .map(|(object, _, h)| SceneHit::on(object, h))
    }

    /// Nearest hit on object `o` before `t_max`, `ray` in world space.
    #[inline(always)]
    fn object_hit(&self, o: u32, ray: &Ray, t_max: f32) -> Option<crate::geometry::Hit> {
        let obj = &self.objects[o as usize];
        match self.displacement(obj, ray) {
            None => obj.intersect(&self.meshes, &self.emitters, &self.polygons, ray, t_max),
            Some(d) => {
                let local = to_object_space(ray, &d, t_max);
                obj.intersect(&self.meshes, &self.emitters, &self.polygons, &local, t_max)
            }
        }
    }

    /// True when anything blocks `ray` within its range (any-hit: stops at the first).
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.occluder(ray).is_some()
    }

    /// Some (object, primitive) blocking `ray` within its range. Where the blocker that the
    /// any-hit query finds may let rays through, the nearest-hit walk decides instead.
    #[inline]
    pub fn occluder(&self, ray: &Ray) -> Option<(u32, u32)> {
        let found = if self.objects.len() == 1 {
            self.object_occluder(0, ray, ray.t_max).map(|p| (0, p))
        } else {
            self.occluder_skipping(ray, None)
        };
        match found {
            Some((o, p)) if self.see_through_any && self.may_let_through(o, p) => {
                self.intersect(ray).map(|h| (h.object, h.prim))
            }
            found => found,
        }
    }

    /// Whether primitive `prim` of object `object` has a material that may let rays through.
    #[inline]
    fn may_let_through(&self, object: u32, prim: u32) -> bool {
        let hit = SceneHit {
            t: 0.0,
            object,
            prim,
            u: 0.0,
            v: 0.0,
        };
        let m = self.hit_material(&hit) as usize;
        self.see_through.get(m).copied().unwrap_or(false)
    }

    /// Some (object, primitive) other than of object `skip` blocking `ray`, through the top
    /// level.
    #[inline]
    fn occluder_skipping(&self, ray: &Ray, skip: Option<u32>) -> Option<(u32, u32)> {
        let mut found = None;
        self.top.any(ray, |o, t_max| {
            if Some(o) == skip {
                return false;
            }
            match self.object_occluder(o, ray, t_max) {
                Some(p) => {
                    found = Some((o, p));
                    true
                }
                None => false,
            }
        });
        found
    }

    /// Some primitive of object `o` blocking `ray` before `t_max`, `ray` in world space.
    #[inline(always)]
    fn object_occluder(&self, o: u32, ray: &Ray, t_max: f32) -> Option<u32> {
        let obj = &self.objects[o as usize];
        let r = match self.displacement(obj, ray) {
            None => Ray { t_max, ..*ray },
            Some(d) => to_object_space(ray, &d, t_max),
        };
        obj.occluder(&self.meshes, &self.emitters, &self.polygons, &r)
    }

    /// True when primitive `prim` of `object` blocks `ray`: a shadow cache's quick test.
    #[inline]
    pub fn prim_occludes(&self, ray: &Ray, object: u32, prim: u32) -> bool {
        if self.see_through_any && self.may_let_through(object, prim) {
            // Whether it blocks this ray depends on where the ray meets it: no quick answer.
            return false;
        }
        let obj = &self.objects[object as usize];
        match self.displacement(obj, ray) {
            None => obj.prim_occludes(&self.meshes, &self.emitters, &self.polygons, ray, prim),
            Some(d) => {
                let local = to_object_space(ray, &d, ray.t_max);
                obj.prim_occludes(&self.meshes, &self.emitters, &self.polygons, &local, prim)
            }
        }
    }

    /// For a moving object, its displacement at the ray's time (from where it was built).
    #[inline]
    fn displacement(&self, obj: &Object, ray: &Ray) -> Option<crate::math::Transform> {
        (obj.motion != Object::STATIC)
            .then(|| self.motions[obj.motion as usize].displacement_at(ray.time))
    }

    /// Surface point, normals and material of a hit returned by [`Scene::intersect`].
    /// Inlined for static objects: out of line, the answer went through memory and its
    /// loads stalled on store forwarding (perf).
    #[inline]
    pub fn surface(&self, ray: &Ray, hit: &SceneHit) -> SurfaceInteraction {
        let obj = &self.objects[hit.object as usize];
        match self.displacement(obj, ray) {
            None => self.surface_as_built(obj, ray, hit),
            Some(d) => self.surface_displaced(obj, ray, hit, &d),
        }
    }

    /// [`Scene::surface`] of a moving object, displaced by `d` at the ray's time.
    #[inline(never)]
    fn surface_displaced(
        &self,
        obj: &Object,
        ray: &Ray,
        hit: &SceneHit,
        d: &crate::math::Transform,
    ) -> SurfaceInteraction {
        let local = to_object_space(ray, d, ray.t_max);
        let si = self.surface_as_built(obj, &local, hit);
        let ng = d.normal(si.ng).normalize();
        SurfaceInteraction {
            p: d.point(si.p),
            ng,
            ns: d.normal(si.ns).try_normalize().unwrap_or(ng),
            ..si
        }
    }

    /// [`Scene::surface`] for the object where it was built, `ray` in that frame.
    #[inline(always)]
    fn surface_as_built(&self, obj: &Object, ray: &Ray, hit: &SceneHit) -> SurfaceInteraction {
        match &obj.shape {
            Shape::Sphere(s) => {
                let (p, n) = s.surface(ray, hit.t);
                SurfaceInteraction {
                    p,
                    ng: n,
                    ns: n,
                    material: obj.material,
                    emitter: self.emitter_at(hit.object, 0),
                }
            }
            Shape::Ellipsoid(e) => {
                let (p, n) = e.surface(ray, hit.t);
                SurfaceInteraction {
                    p,
                    ng: n,
                    ns: n,
                    material: obj.material,
                    emitter: self.emitter_at(hit.object, 0),
                }
            }
            Shape::Primitive(pr) => {
                let s = pr.surface(ray, hit.t, hit.prim);
                SurfaceInteraction {
                    p: s.p,
                    ng: s.n,
                    ns: s.n,
                    material: obj.material,
                    emitter: self.emitter_at(hit.object, hit.prim),
                }
            }
            Shape::Polygon(i) => self.polygon_surface(obj, *i, ray, hit),
            Shape::Emitter(i) => {
                let n = self.emitters[*i as usize].normal;
                // A light is black apart from its emission: the default material reflects
                // nothing but its ambient term, so lights use an all-zero one.
                SurfaceInteraction {
                    p: ray.at(hit.t),
                    ng: n,
                    ns: n,
                    material: u32::MAX,
                    emitter: Some(*i),
                }
            }
            Shape::Mesh { mesh, to_world } => {
                let m = &self.meshes[*mesh as usize];
                let tri = m.mesh.triangle(hit.prim);
                let w0 = 1.0 - hit.u - hit.v;
                let p = tri.p[0] * w0 + tri.p[1] * hit.u + tri.p[2] * hit.v;
                let ng = tri.normal();
                let ns = m.mesh.shading_normal(hit.prim, hit.u, hit.v);
                let (p, ng, ns) = match to_world {
                    None => (p, ng, ns),
                    Some(t) => (t.point(p), t.normal(ng), ns.map(|n| t.normal(n))),
                };
                let ng = ng.normalize();
                let ns = match ns.and_then(|n| n.try_normalize()) {
                    // Keep the shading normal on the geometric side.
                    Some(n) if n.dot(ng) < 0.0 => -n,
                    Some(n) => n,
                    None => ng,
                };
                SurfaceInteraction {
                    p,
                    ng,
                    ns,
                    material: m.material_of(hit.prim, obj.material),
                    emitter: self.emitter_at(hit.object, hit.prim),
                }
            }
        }
    }

    /// [`Material::is_lambertian`] of [`Scene::material_at`]`(i)`.
    #[inline]
    pub fn is_lambertian(&self, i: u32) -> bool {
        match self.lambertian.get(i as usize) {
            Some(&l) => l,
            None => Material::BLACK.is_lambertian(),
        }
    }

    /// The material of a surface (all zero for quad lights).
    #[inline]
    pub fn material(&self, si: &SurfaceInteraction) -> &Material {
        self.material_at(si.material)
    }

    /// Material `i` of [`Scene::materials`]; all zero when out of range (quad lights).
    #[inline]
    pub fn material_at(&self, i: u32) -> &Material {
        const BLACK: Material = Material::BLACK;
        self.materials.get(i as usize).unwrap_or(&BLACK)
    }

    /// Bounds of all geometry.
    pub fn bounds(&self) -> Aabb {
        self.top.bounds()
    }

    /// The ray cone of a camera ray at its origin (`texture/footprint.rs`): from a pinhole
    /// width 0, spreading at the angle of one pixel; from an orthographic camera a pixel's
    /// world size, not spreading.
    #[inline]
    pub fn camera_cone(&self) -> RayCone {
        self.camera_cone
    }

    /// Bytes of decoded texture images.
    pub fn texture_bytes(&self) -> usize {
        self.texture_bytes
    }

    /// How many primitives of each kind the scene holds.
    pub fn counts(&self) -> PrimitiveCounts {
        let mut c = PrimitiveCounts {
            merged: self.merged_placements,
            ..PrimitiveCounts::default()
        };
        for m in &self.meshes {
            c.triangles += m.mesh.len();
            c.smooth_triangles += m
                .mesh
                .normal_indices
                .iter()
                .filter(|n| n[0] != u32::MAX)
                .count();
        }
        for o in &self.objects {
            match o.shape {
                Shape::Emitter(_) => {}
                Shape::Sphere(_) => c.spheres += 1,
                Shape::Ellipsoid(_) => c.ellipsoids += 1,
                Shape::Primitive(p) => match p.geom {
                    crate::geometry::Geom::Cylinder(_) => c.cylinders += 1,
                    crate::geometry::Geom::Cone(_) => c.cones += 1,
                    crate::geometry::Geom::Cuboid(_) => c.boxes += 1,
                    crate::geometry::Geom::Disk(_) => c.disks += 1,
                    crate::geometry::Geom::PartialSphere(_) => c.partial_spheres += 1,
                },
                Shape::Polygon(_) => c.polygons += 1,
                Shape::Mesh { mesh, .. } => {
                    c.instanced_triangles += self.meshes[mesh as usize].mesh.len();
                    // The scene file's own triangles are placed once; the others are instances.
                    c.instances += !self.meshes[mesh as usize].scene_triangles as usize;
                }
            }
        }
        c
    }

    /// Heap bytes of the meshes' vertex data and indices
    /// ([`crate::geometry::TriangleMesh::attribute_bytes`])
    /// with their per-triangle materials: what the scene's triangles hold apart from their
    /// structures.
    pub fn mesh_bytes(&self) -> usize {
        self.meshes
            .iter()
            .map(|m| {
                m.mesh.attribute_bytes()
                    + m.triangle_material.capacity() * std::mem::size_of::<u32>()
            })
            .sum()
    }

    /// Heap bytes of the acceleration structures built so far.
    pub fn accel_bytes(&self) -> usize {
        self.top.memory_bytes()
            + self
                .meshes
                .iter()
                .filter(|m| m.is_built())
                .map(|m| m.accel().memory_bytes())
                .sum::<usize>()
    }
}
