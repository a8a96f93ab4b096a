use super::{RenderSettings, Scene};
use crate::accel::Bvh;
use crate::camera::{CameraError, PinholeCamera};
use crate::geometry::{Ellipsoid, PrimRef, Sphere, Triangle};
use crate::light::Light;
use crate::material::Material;
use crate::math::{Aabb, Transform, Vec3};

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
    /// A sphere radius that is not a positive finite number.
    #[error("sphere radius must be a positive finite number, got {0}")]
    BadRadius(f32),
    /// A non-finite number in geometry or lights.
    #[error("{0} is not a finite number")]
    NotFinite(&'static str),
    /// A light with negative colour or radiance.
    #[error("light colour must not be negative")]
    NegativeLight,
}

#[derive(Clone, Copy, Debug)]
struct CameraSpec {
    from: Vec3,
    at: Vec3,
    up: Vec3,
    fovy: f32,
}

/// Collects geometry, materials, lights, camera and settings, then builds a [`Scene`].
#[derive(Debug, Default)]
pub struct SceneBuilder {
    /// Settings, filled by the parser or the caller.
    pub settings: RenderSettings,
    size_set: bool,
    camera: Option<CameraSpec>,
    lights: Vec<Light>,
    materials: Vec<Material>,
    prims: Vec<PrimRef>,
    prim_material: Vec<u32>,
    triangles: Vec<Triangle>,
    triangle_normals: Vec<u32>,
    vertex_normals: Vec<[Vec3; 3]>,
    spheres: Vec<Sphere>,
    ellipsoids: Vec<Ellipsoid>,
    degenerate: usize,
}

fn finite(v: Vec3, what: &'static str) -> Result<(), BuildError> {
    v.is_finite()
        .then_some(())
        .ok_or(BuildError::NotFinite(what))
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

    /// Sets the camera (validated in [`SceneBuilder::build`], once the image size is known).
    pub fn camera(&mut self, from: Vec3, at: Vec3, up: Vec3, fovy_degrees: f32) {
        self.camera = Some(CameraSpec {
            from,
            at,
            up,
            fovy: fovy_degrees,
        });
    }

    /// Registers a material and returns its index; consecutive objects with the same material
    /// share one entry.
    pub fn material(&mut self, m: Material) -> u32 {
        if self.materials.last() != Some(&m) {
            self.materials.push(m);
        }
        self.materials.len() as u32 - 1
    }

    /// Adds a sphere (object-space centre and radius) under `to_world`.
    pub fn sphere(
        &mut self,
        center: Vec3,
        radius: f32,
        to_world: &Transform,
        material: u32,
    ) -> Result<(), BuildError> {
        finite(center, "sphere centre")?;
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(BuildError::BadRadius(radius));
        }
        // Similarity transforms keep it a sphere: cheaper and more precise to intersect.
        let prim = match to_world.uniform_scale() {
            Some(s) => {
                let world = Sphere {
                    center: to_world.point(center),
                    radius: radius * s,
                };
                self.spheres.push(world);
                PrimRef::Sphere(self.spheres.len() as u32 - 1)
            }
            None => {
                self.ellipsoids.push(Ellipsoid {
                    sphere: Sphere { center, radius },
                    to_world: *to_world,
                });
                PrimRef::Ellipsoid(self.ellipsoids.len() as u32 - 1)
            }
        };
        self.push_prim(prim, material);
        Ok(())
    }

    /// Adds a world-space triangle, with optional world-space vertex normals. Returns
    /// `Ok(false)` when the triangle is degenerate (zero area) and was skipped.
    pub fn triangle(
        &mut self,
        p: [Vec3; 3],
        normals: Option<[Vec3; 3]>,
        material: u32,
    ) -> Result<bool, BuildError> {
        for v in p {
            finite(v, "vertex")?;
        }
        let tri = Triangle { p };
        if tri.is_degenerate() {
            self.degenerate += 1;
            return Ok(false);
        }
        let normal_index = match normals {
            Some(n) => {
                for v in n {
                    finite(v, "vertex normal")?;
                }
                self.vertex_normals.push(n);
                self.vertex_normals.len() as u32 - 1
            }
            None => u32::MAX,
        };
        self.triangles.push(tri);
        self.triangle_normals.push(normal_index);
        self.push_prim(PrimRef::Triangle(self.triangles.len() as u32 - 1), material);
        Ok(true)
    }

    /// Adds a light.
    pub fn light(&mut self, light: Light) -> Result<(), BuildError> {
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

    /// Number of degenerate triangles skipped so far.
    pub fn degenerate_triangles(&self) -> usize {
        self.degenerate
    }

    fn push_prim(&mut self, prim: PrimRef, material: u32) {
        self.prims.push(prim);
        self.prim_material.push(material);
    }

    /// Validates the camera and builds the acceleration structure.
    pub fn build(mut self) -> Result<Scene, BuildError> {
        if !self.size_set {
            return Err(BuildError::NoSize);
        }
        let spec = self.camera.ok_or(BuildError::NoCamera)?;
        let camera = PinholeCamera::look_at(
            spec.from,
            spec.at,
            spec.up,
            spec.fovy,
            self.settings.width,
            self.settings.height,
        )
        .map_err(BuildError::Camera)?;
        if self.materials.is_empty() {
            self.materials.push(Material::default());
        }
        let bounds: Vec<Aabb> = self
            .prims
            .iter()
            .map(|p| match *p {
                PrimRef::Triangle(i) => self.triangles[i as usize].bounds(),
                PrimRef::Sphere(i) => self.spheres[i as usize].bounds(),
                PrimRef::Ellipsoid(i) => self.ellipsoids[i as usize].bounds(),
            })
            .collect();
        let bvh = Bvh::build(&bounds);
        Ok(Scene {
            camera,
            settings: self.settings,
            lights: self.lights,
            materials: self.materials,
            prims: self.prims,
            prim_material: self.prim_material,
            triangles: self.triangles,
            triangle_normals: self.triangle_normals,
            vertex_normals: self.vertex_normals,
            spheres: self.spheres,
            ellipsoids: self.ellipsoids,
            bvh,
        })
    }
}
