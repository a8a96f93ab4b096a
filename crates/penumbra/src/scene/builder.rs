use super::object::{Object, Shape, SharedMesh};
use super::{RenderSettings, Scene};
use crate::accel::Accelerator;
use crate::camera::CameraError;
use crate::geometry::{
    Ellipsoid, Geom, PartialSphere, Polygon, PolygonError, Primitive, Sphere, Triangle,
    TriangleMesh,
};
use crate::light::planar::PlanarEmitters;
use crate::light::Light;
use crate::material::Material;
use crate::math::{Aabb, Motion, Transform, Vec2, Vec3};
use glam::DMat4;
use rayon::prelude::*;

mod camera;
mod files_read;
mod primitives;
mod queries;
mod tangents;

/// Why a scene could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BuildError {
    /// No camera was given.
    #[error("the scene has no camera (add a `camera` command)")]
    NoCamera,
    /// No image size was given.
    #[error("the scene has no image size (add a `size` command)")]
    NoSize,
    /// The camera parameters are unusable.
    #[error("bad camera: {0}")]
    Camera(CameraError),
    /// A thin lens (a radius above 0) was given with an orthographic camera.
    #[error(
        "a thin lens cannot be used with an orthographic camera (give the lens radius 0, or \
         use a perspective camera)"
    )]
    LensWithOrthographic,
    /// A sphere radius that is not a positive finite number.
    #[error("sphere radius must be a positive finite number, got {0}")]
    BadRadius(f32),
    /// A non-finite number in geometry or lights.
    #[error("{0} is not a finite number")]
    NotFinite(&'static str),
    /// An emissive object was given a motion.
    #[error("emissive objects (lights) cannot move: motion blur of lights is not supported")]
    MovingLight,
    /// A light with negative colour or radiance.
    #[error("light colour must not be negative")]
    NegativeLight,
    /// A primitive's size that is not a positive finite number.
    #[error("{0} must be a positive finite number, got {1}")]
    BadSize(&'static str, f32),
    /// A box whose corners do not span a volume.
    #[error("box corners must satisfy min < max on every axis, got min {0} and max {1}")]
    BadBox(Vec3, Vec3),
    /// A partial sphere whose clips, clamped as pbrt-v4 clamps them, keep no area.
    #[error(
        "the partial sphere keeps nothing: heights {0} to {1} (clamped to the radius), phimax \
         {2} degrees (clamped to 0..360); it needs ymin < ymax and phimax > 0"
    )]
    EmptyPartialSphere(f32, f32, f32),
    /// A disk's hole that is negative or not smaller than the disk.
    #[error("disk inner radius must be at least 0 and below the radius {1}, got {0}")]
    BadInnerRadius(f32, f32),
    /// A disk sector of no angle, over a full turn, or without a frame in the disk's plane.
    #[error(
        "a disk sector needs 0 < phimax <= 360 degrees and a frame in the disk's plane, got \
         {0} degrees"
    )]
    BadSector(f32),
    /// A disk normal that is zero or not finite.
    #[error("disk normal must be a non-zero finite vector")]
    BadNormal,
    /// Polygon vertices that make no polygon.
    #[error("{0}")]
    BadPolygon(#[from] PolygonError),
    /// A mesh index that does not exist.
    #[error("mesh {0} does not exist")]
    NoSuchMesh(u32),
    /// A spot light's direction or cone that is unusable.
    #[error("{0}")]
    BadSpot(#[from] crate::light::SpotError),
}

/// Collects geometry, materials, lights, camera and settings, then builds a [`Scene`].
#[derive(Debug)]
pub struct SceneBuilder {
    /// Settings, filled by the parser or the caller.
    pub settings: RenderSettings,
    size_set: bool,
    camera: Option<camera::CameraSpec>,
    lights: Vec<Light>,
    materials: Vec<Material>,
    material_index: std::collections::HashMap<Vec<u32>, u32>,
    /// World-space triangles declared one by one (the course's `tri`), gathered in one mesh.
    loose: TriangleMesh,
    loose_material: Vec<u32>,
    meshes: Vec<super::bake::BuilderMesh>,
    /// Bounds of each of `meshes`, for checking instances.
    mesh_bounds: Vec<Aabb>,
    objects: Vec<Object>,
    polygons: Vec<Polygon>,
    degenerate: usize,
    /// (open, close) transforms of each distinct motion.
    motions: Vec<(DMat4, DMat4)>,
    /// Motion of the objects added now ([`Object::STATIC`]: none).
    current_motion: u32,
    /// Loose triangles added while a motion was set, by motion.
    moving_loose: std::collections::BTreeMap<u32, (TriangleMesh, Vec<u32>)>,
    /// Textures and the environment light.
    pub(super) appearance: super::appearance::Appearance,
    /// The files the scene was read from ([`SceneBuilder::record_file`]).
    files_read: Vec<std::path::PathBuf>,
}

impl Default for SceneBuilder {
    fn default() -> Self {
        SceneBuilder {
            settings: RenderSettings::default(),
            size_set: false,
            camera: None,
            lights: Vec::new(),
            materials: Vec::new(),
            material_index: Default::default(),
            loose: TriangleMesh::default(),
            loose_material: Vec::new(),
            meshes: Vec::new(),
            mesh_bounds: Vec::new(),
            objects: Vec::new(),
            polygons: Vec::new(),
            degenerate: 0,
            motions: Vec::new(),
            current_motion: Object::STATIC,
            moving_loose: Default::default(),
            appearance: Default::default(),
            files_read: Vec::new(),
        }
    }
}

/// Top levels of at most this many objects are tested directly, without a structure.
const TOP_LEVEL_DIRECT: usize = 3;

fn finite(v: Vec3, what: &'static str) -> Result<(), BuildError> {
    v.is_finite()
        .then_some(())
        .ok_or(BuildError::NotFinite(what))
}

/// A positive finite size.
/// A sphere's centre finite and its radius a positive finite number.
fn check_sphere(center: Vec3, radius: f32) -> Result<(), BuildError> {
    finite(center, "sphere centre")?;
    if !(radius > 0.0 && radius.is_finite()) {
        return Err(BuildError::BadRadius(radius));
    }
    Ok(())
}

fn positive(what: &'static str, x: f32) -> Result<(), BuildError> {
    (x > 0.0 && x.is_finite())
        .then_some(())
        .ok_or(BuildError::BadSize(what, x))
}

/// A transform whose f32 matrices (forward and inverse) are finite.
fn finite_transform(t: &Transform, what: &'static str) -> Result<(), BuildError> {
    let ok = t.matrix().is_finite() && t.inverse().matrix().is_finite();
    ok.then_some(()).ok_or(BuildError::NotFinite(what))
}

/// A non-empty box with finite corners.
fn valid_bounds(b: &Aabb) -> bool {
    !b.is_empty() && b.min.is_finite() && b.max.is_finite()
}

impl SceneBuilder {
    /// An empty builder with default settings.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the image size.
    pub fn size(&mut self, width: u32, height: u32) {
        self.settings.width = width;
        self.settings.height = height;
        self.size_set = true;
    }

    /// Objects added from now on move from transform `open` (at shutter open: where their
    /// geometry is given) to `close` (at shutter close); `None` (or equal transforms): they
    /// stand still.
    pub fn set_motion(&mut self, motion: Option<(DMat4, DMat4)>) {
        self.current_motion = match motion {
            Some((open, close)) if open != close => {
                if self.motions.last() != Some(&(open, close)) {
                    self.motions.push((open, close));
                }
                self.motions.len() as u32 - 1
            }
            _ => Object::STATIC,
        };
    }

    /// Registers a material and returns its index; equal materials share one entry.
    pub fn material(&mut self, m: Material) -> u32 {
        let key = m.key();
        if let Some(&i) = self.material_index.get(&key) {
            return i;
        }
        self.materials.push(m);
        let i = self.materials.len() as u32 - 1;
        self.material_index.insert(key, i);
        i
    }

    /// Material `i` as registered by [`SceneBuilder::material`].
    pub fn material_at(&self, i: u32) -> Option<&Material> {
        self.materials.get(i as usize)
    }

    /// Adds a sphere (object-space centre and radius) under `to_world`.
    pub fn sphere(
        &mut self,
        center: Vec3,
        radius: f32,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        check_sphere(center, radius)?;
        finite_transform(to_world, "sphere transform")?;
        // Similarity transforms keep it a sphere: cheaper and more precise to intersect.
        let shape = match to_world.uniform_scale() {
            Some(s) => {
                let (center, radius) = (to_world.point(center), radius * s);
                finite(center, "sphere centre in world space")?;
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(BuildError::BadRadius(radius));
                }
                Shape::Sphere(Sphere { center, radius })
            }
            None => Shape::Ellipsoid(Ellipsoid {
                sphere: Sphere { center, radius },
                to_world: *to_world,
            }),
        };
        let object = Object {
            shape,
            material,
            motion: self.current_motion,
        };
        if !valid_bounds(&object.bounds(&[], &[], &[])) {
            return Err(BuildError::NotFinite("sphere extent in world space"));
        }
        self.objects.push(object);
        Ok(())
    }

    /// Adds a world-space triangle, with optional world-space vertex normals and texture
    /// coordinates. Returns `Ok(false)` when the triangle is degenerate (zero area) and was
    /// skipped.
    pub fn triangle(
        &mut self,
        p: [Vec3; 3],
        normals: Option<[Vec3; 3]>,
        uvs: Option<[Vec2; 3]>,
        material: u32,
    ) -> Result<bool, BuildError> {
        for v in p {
            finite(v, "vertex")?;
        }
        if (Triangle { p }).is_degenerate() {
            self.degenerate += 1;
            return Ok(false);
        }
        let (m, materials) = if self.current_motion == Object::STATIC {
            (&mut self.loose, &mut self.loose_material)
        } else {
            let (m, mats) = self.moving_loose.entry(self.current_motion).or_default();
            (m, mats)
        };
        let base = m.positions.len() as u32;
        m.positions.extend_from_slice(&p);
        m.indices.push([base, base + 1, base + 2]);
        match normals {
            Some(n) => {
                for v in n {
                    finite(v, "vertex normal")?;
                }
                // Earlier flat triangles get the flat marker once the first normals appear.
                m.normal_indices.resize(m.indices.len() - 1, [u32::MAX; 3]);
                let nb = m.normals.len() as u32;
                m.normals.extend_from_slice(&n);
                m.normal_indices.push([nb, nb + 1, nb + 2]);
            }
            None if !m.normal_indices.is_empty() => m.normal_indices.push([u32::MAX; 3]),
            None => {}
        }
        match uvs {
            Some(uv) => {
                if !uv.iter().all(|t| t.is_finite()) {
                    return Err(BuildError::NotFinite("texture coordinate"));
                }
                m.uv_indices.resize(m.indices.len() - 1, [u32::MAX; 3]);
                let ub = m.uvs.len() as u32;
                m.uvs.extend_from_slice(&uv);
                m.uv_indices.push([ub, ub + 1, ub + 2]);
            }
            None if !m.uv_indices.is_empty() => m.uv_indices.push([u32::MAX; 3]),
            None => {}
        }
        materials.push(material);
        Ok(true)
    }

    /// Adds a shared mesh (to be placed by [`SceneBuilder::instance`]). `triangle_material`
    /// is empty or holds a material index (or `u32::MAX` for the instance's) per triangle.
    pub fn mesh(&mut self, mesh: TriangleMesh, triangle_material: Vec<u32>, name: &str) -> u32 {
        self.mesh_bounds.push(mesh.bounds());
        self.meshes
            .push((mesh, triangle_material, name.to_string()));
        self.meshes.len() as u32 - 1
    }

    /// Places mesh `mesh` under `to_world` with `material` for triangles without their own.
    pub fn instance(
        &mut self,
        mesh: u32,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        if mesh as usize >= self.meshes.len() {
            return Err(BuildError::NoSuchMesh(mesh));
        }
        finite_transform(to_world, "instance transform")?;
        let b = self.mesh_bounds[mesh as usize];
        if !b.is_empty() && !valid_bounds(&super::object::transform_bounds(&b, to_world)) {
            return Err(BuildError::NotFinite("mesh extent in world space"));
        }
        let to_world = (*to_world != Transform::IDENTITY).then_some(*to_world);
        // The loose-triangle mesh takes index 0 at build time.
        self.objects.push(Object {
            shape: Shape::Mesh {
                mesh: mesh + 1,
                to_world,
            },
            material,
            motion: self.current_motion,
        });
        Ok(())
    }

    /// Adds a light (a spot's direction made unit: [`Light::checked`]).
    pub fn light(&mut self, light: Light) -> Result<(), BuildError> {
        let light = light.checked()?;
        let (color, geometry) = match light {
            Light::Point {
                position,
                color,
                attenuation,
            } => {
                finite(attenuation, "attenuation")?;
                (color, position)
            }
            Light::Directional { direction, color } => (color, direction),
            Light::Spot {
                position, color, ..
            } => (color, position),
            Light::Quad {
                corner,
                edge_ab,
                edge_ac,
                radiance,
            } => {
                finite(edge_ab, "light edge")?;
                finite(edge_ac, "light edge")?;
                (radiance, corner)
            }
        };
        finite(color, "light colour")?;
        finite(geometry, "light position")?;
        if color.min_element() < 0.0 {
            return Err(BuildError::NegativeLight);
        }
        self.lights.push(light);
        Ok(())
    }

    /// Validates the camera and builds the acceleration structures (mesh structures lazily
    /// unless `settings.lazy_build` is off).
    pub fn build(mut self) -> Result<Scene, BuildError> {
        if !self.size_set {
            return Err(BuildError::NoSize);
        }
        let spec = self.camera.ok_or(BuildError::NoCamera)?;
        let (width, height) = (self.settings.width, self.settings.height);
        let camera = spec.camera(width, height, self.settings.lens)?;
        let filter = crate::sampling::FilterSampler::new(self.settings.filter);
        if self.materials.is_empty() {
            self.materials.push(Material::default());
        }
        let kind = self.settings.accel;
        self.generate_normal_map_tangents();
        // A lazy build exists to leave unseen meshes unbuilt: merging would build them all.
        let merged_placements = match self.settings.lazy_build {
            true => 0,
            false => super::bake::merge_single_placements(
                &mut self.loose,
                &mut self.loose_material,
                &mut self.meshes,
                &mut self.objects,
            ),
        };
        let mut meshes = vec![SharedMesh::new(
            std::mem::take(&mut self.loose),
            std::mem::take(&mut self.loose_material),
            "scene triangles".to_string(),
            kind,
        )
        .of_scene_triangles()];
        meshes.extend(
            self.meshes
                .into_iter()
                .map(|(m, tm, name)| SharedMesh::new(m, tm, name, kind)),
        );
        let mut objects = self.objects;
        if !meshes[0].mesh.is_empty() {
            objects.push(Object::new(
                Shape::Mesh {
                    mesh: 0,
                    to_world: None,
                },
                0,
            ));
        }
        // Moving loose triangles: one world-space mesh per motion.
        for (motion, (mesh, materials)) in std::mem::take(&mut self.moving_loose) {
            objects.push(Object {
                shape: Shape::Mesh {
                    mesh: meshes.len() as u32,
                    to_world: None,
                },
                material: 0,
                motion,
            });
            meshes.push(
                SharedMesh::new(mesh, materials, "moving triangles".into(), kind)
                    .of_scene_triangles(),
            );
        }
        let motions = self
            .motions
            .iter()
            .map(|&(open, close)| {
                Motion::new(open, close, self.settings.shutter).ok_or(BuildError::NotFinite(
                    "motion transform (singular or not decomposable)",
                ))
            })
            .collect::<Result<Vec<_>, _>>()?;

        if !self.settings.lazy_build {
            meshes.par_iter().for_each(|m| {
                m.accel();
            });
        }
        let super::emitters::Collected {
            emitters,
            object_emitters,
            maps: emission_maps,
        } = super::emitters::collect(
            &self.lights,
            &self.materials,
            &self.appearance.textures,
            &meshes,
            &self.polygons,
            &mut objects,
        );
        let emitter_cdf = super::emitters::power_cdf(&emitters);
        let light_bvh = (self.settings.light_selection == super::LightSelection::Bvh)
            .then(|| crate::light::bvh::LightBvh::new(&emitters));
        // Textured and two-sided emitters count as curved: the lanes sample constant
        // one-sided planar ones only.
        let emitters_planar = emitters
            .iter()
            .all(|e| crate::light::planar::corners(e).is_some());
        // Lights are sampled where they are built; one that moved would be lit wrongly.
        if objects
            .iter()
            .zip(&object_emitters)
            .any(|(o, e)| o.motion != Object::STATIC && !e.is_empty())
        {
            return Err(BuildError::MovingLight);
        }
        let bounds: Vec<Aabb> = objects
            .iter()
            .map(|o| {
                let b = o.bounds(&meshes, &emitters, &self.polygons);
                match motions.get(o.motion as usize) {
                    Some(m) => m.swept_bounds(&b),
                    None => b,
                }
            })
            .collect();
        // A structure over a handful of objects costs more per ray than testing them.
        let top_kind = if bounds.len() <= TOP_LEVEL_DIRECT {
            crate::accel::AccelKind::BruteForce
        } else {
            kind
        };
        let top = Accelerator::build(top_kind, &bounds);
        let batch_object = super::batch::batch_object(&objects, &meshes);
        let batch_others = batch_object
            .filter(|_| objects.len() > 1)
            .and_then(|o| super::batch_lanes::LaneObjects::new(&objects, &emitters, o));
        let lambertian = self.materials.iter().map(Material::is_lambertian).collect();
        let flags = super::appearance::MaterialFlags::new(&self.materials);
        let planar_emitters = PlanarEmitters::new(&emitters, &emitter_cdf, |i| {
            super::emitters::choice_probability(&emitter_cdf, i)
        });
        let panes_any = self.materials.iter().any(Material::is_thin_pane);
        let camera_cone = match self.settings.mipmap {
            true => camera.pixel_cone(),
            false => crate::texture::RayCone::camera(0.0),
        };
        let punctual = super::punctual::PunctualLights::new(&self.lights, top.bounds());
        let light_split = super::light_split::LightSplit::of_scene(
            self.appearance.environment.as_ref(),
            &emitters,
            &punctual,
            top.bounds(),
        );
        Ok(Scene {
            light_split,
            punctual,
            filter,
            settings: self.settings,
            lights: self.lights,
            materials: self.materials,
            meshes,
            objects,
            polygons: self.polygons,
            emitters,
            object_emitters,
            emission_maps,
            batch_object,
            batch_others,
            emitter_cdf,
            light_bvh,
            emitters_planar,
            planar_emitters,
            lambertian,
            motions,
            top,
            merged_placements,
            see_through_any: flags.see_through.contains(&true),
            panes_any,
            textured_any: flags.textured.contains(&true),
            uv_set1_any: flags.uv_set1_any,
            textured: flags.textured,
            see_through: flags.see_through,
            texture_bytes: self.appearance.cache.memory_bytes(),
            textures: self.appearance.textures,
            environment: self.appearance.environment,
            environment_visible: !self.appearance.environment_hidden,
            camera_cone,
            camera,
        })
    }
}
