//! Surfaces and texture coordinates of the analytic primitives besides spheres (cylinders,
//! cones, boxes, disks: [`Shape::Primitive`]) and of planar polygons ([`Shape::Polygon`]).

use super::object::{to_object_space, Object, Shape};
use super::{Scene, SceneHit, SurfaceInteraction, TexturePoint};
use crate::math::Ray;

impl Scene {
    /// [`Scene::surface`] of a hit on polygon `index`, `ray` in the object's frame as built.
    /// An emissive polygon is sampled as the triangles of its triangulation, one emitter
    /// each: the hit's emitter is the triangle that holds it.
    #[inline(never)]
    pub(super) fn polygon_surface(
        &self,
        obj: &Object,
        index: u32,
        ray: &Ray,
        hit: &SceneHit,
    ) -> SurfaceInteraction {
        let poly = &self.polygons[index as usize];
        let s = poly.surface(ray.at(hit.t));
        let emitter = match self.object_emitters[hit.object as usize].is_empty() {
            true => None,
            false => self.emitter_at(hit.object, poly.triangle_at(s.p)),
        };
        SurfaceInteraction {
            p: s.p,
            ng: s.n,
            ns: s.n,
            material: obj.material,
            emitter,
        }
    }

    /// The texture coordinates and world derivatives at a hit on a primitive or polygon
    /// (see each shape's `surface` for its parameterisation), moved with the object.
    pub(super) fn primitive_texture_point(
        &self,
        ray: &Ray,
        hit: &SceneHit,
    ) -> Option<TexturePoint> {
        let obj = &self.objects[hit.object as usize];
        let d = (obj.motion != Object::STATIC)
            .then(|| self.motions[obj.motion as usize].displacement_at(ray.time));
        let local = match &d {
            Some(d) => to_object_space(ray, d, ray.t_max),
            None => *ray,
        };
        let (uv, mut dpdu, mut dpdv) = match &obj.shape {
            Shape::Primitive(p) => {
                let s = p.surface(&local, hit.t, hit.prim);
                (s.uv, s.dpdu, s.dpdv)
            }
            Shape::Polygon(i) => {
                let s = self.polygons[*i as usize].surface(local.at(hit.t));
                (s.uv, s.dpdu, s.dpdv)
            }
            _ => return None,
        };
        if let Some(d) = d {
            (dpdu, dpdv) = (d.vector(dpdu), d.vector(dpdv));
        }
        let area = dpdu.cross(dpdv).length();
        Some(TexturePoint {
            uv,
            dpdu,
            dpdv,
            uv_per_area: if area > 0.0 { 1.0 / area } else { 0.0 },
        })
    }
}
