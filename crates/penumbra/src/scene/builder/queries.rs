//! What a [`SceneBuilder`] holds so far, asked before the build: bounds for framing a
//! camera, whether anything emits, and the advisories every front end reports.

use super::super::object::{transform_bounds, Shape};
use super::SceneBuilder;
use crate::light::Light;
use crate::math::{Aabb, Vec3};

impl SceneBuilder {
    /// The bounds of the geometry added so far (loose triangles, placed meshes and the
    /// analytic shapes; lights left out), for framing a camera before the build.
    pub fn bounds(&self) -> Aabb {
        let mut b = self.loose.bounds();
        for o in &self.objects {
            let part = match &o.shape {
                Shape::Primitive(p) => p.bounds(),
                Shape::Polygon(i) => self.polygons[*i as usize].bounds(),
                Shape::Sphere(s) => s.bounds(),
                Shape::Ellipsoid(e) => e.bounds(),
                Shape::Mesh { mesh, to_world } => {
                    // Mesh `k` is `meshes[k - 1]` here: the loose mesh takes index 0 at build.
                    let local = self.mesh_bounds[*mesh as usize - 1];
                    match to_world {
                        Some(t) if !local.is_empty() => transform_bounds(&local, t),
                        _ => local,
                    }
                }
                Shape::Emitter(_) => Aabb::EMPTY,
            };
            b = b.union(&part);
        }
        b
    }

    /// Whether anything emits: a light, or a material with an emission or an emission map
    /// (which any placed surface may use).
    pub fn has_light(&self) -> bool {
        !self.lights.is_empty()
            || self
                .materials
                .iter()
                .any(|m| m.emission != Vec3::ZERO || m.maps.emission.is_some())
    }

    /// True when nothing can be hit: no sphere, no (non-degenerate) triangle, no instance of a
    /// mesh with triangles, no quad light (those are visible geometry too).
    pub fn is_empty(&self) -> bool {
        self.loose.is_empty()
            && !self.lights.iter().any(|l| matches!(l, Light::Quad { .. }))
            && self.objects.iter().all(|o| match o.shape {
                Shape::Mesh { mesh, .. } => self.meshes[mesh as usize - 1].0.is_empty(),
                _ => false,
            })
    }

    /// Number of emissive spheres under non-uniform scales, cylinders, cones, boxes, disks
    /// and partial spheres (lights that `analyticdirect`, having no closed form for them,
    /// leaves out).
    pub fn emissive_ellipsoids(&self) -> usize {
        self.objects
            .iter()
            .filter(|o| {
                matches!(o.shape, Shape::Ellipsoid(_) | Shape::Primitive(_))
                    && self.materials[o.material as usize].emission.max_element() > 0.0
            })
            .count()
    }

    /// Warnings about the scene as a whole that its settings make true (the content is
    /// valid, but part of it will not render as a user would expect). Every front end reports
    /// them: the `.test` parser at the end of the file, the Python builder when it builds.
    pub fn advisories(&self) -> Vec<String> {
        let mut out = Vec::new();
        let ellipsoids = self.emissive_ellipsoids();
        if ellipsoids > 0
            && self.settings.integrator == crate::scene::IntegratorKind::AnalyticDirect
        {
            out.push(format!(
                "analyticdirect has no closed form for emissive spheres under a non-uniform \
                 scale, cylinders, cones, boxes or disks ({ellipsoids} in this scene): they \
                 light nothing; direct or pathtracer render them"
            ));
        }
        let mapped = self
            .materials
            .iter()
            .filter(|m| m.maps.emission.is_some())
            .count();
        if mapped > 0 && self.settings.integrator == crate::scene::IntegratorKind::AnalyticDirect {
            out.push(format!(
                "analyticdirect's closed forms need constant lights: emitters with emission                  maps ({mapped} materials in this scene) light by their map's mean over each                  triangle (camera rays still see the map); direct or pathtracer follow it"
            ));
        }
        let punctual = self.lights.iter().filter(|l| l.is_punctual()).count();
        if punctual > 0
            && self.settings.integrator == crate::scene::IntegratorKind::PathTracer
            && self.settings.nee == crate::scene::NextEventEstimation::Off
        {
            out.push(format!(
                "pathtracer with nexteventestimation off: the point, spot and directional \
                 lights ({punctual} in this scene) light nothing, as no scattered ray can hit \
                 one; nexteventestimation on or mis samples them"
            ));
        }
        out
    }

    /// Number of degenerate triangles skipped so far.
    pub fn degenerate_triangles(&self) -> usize {
        self.degenerate
    }
}
