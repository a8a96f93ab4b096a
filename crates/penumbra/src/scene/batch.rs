//! Many rays at once through the scene: the path tracer's wavefront asks for every path's
//! next hit, then every shadow ray, as one batch each. A scene that is one static mesh in
//! world space (a room, a Cornell box, a scanned model) hands the batch to the mesh's batch
//! walk ([`crate::geometry::MeshAccel::intersect_batch`], in its exact mode); other scenes
//! answer ray by ray for now. Either way each ray gets what [`Scene::intersect`] and
//! [`Scene::occluded`] give it alone.

use super::{Object, Scene, SceneHit, Shape, SharedMesh};
use crate::geometry::BatchTraversal;
use crate::math::Ray;

impl Scene {
    /// The nearest hit of each of `rays` into `hits` (of the same length).
    pub fn intersect_batch(&self, rays: &[Ray], hits: &mut [Option<SceneHit>]) {
        assert_eq!(rays.len(), hits.len(), "one hit slot per ray");
        let Some(m) = self.sole_world_mesh() else {
            for (hit, ray) in hits.iter_mut().zip(rays) {
                *hit = self.intersect(ray);
            }
            return;
        };
        m.accel()
            .intersect_batch(&m.mesh, rays, BatchTraversal::Exact, &mut |i, hit| {
                hits[i] = hit.filter(|h| h.t < rays[i].t_max).map(|h| SceneHit {
                    t: h.t,
                    object: 0,
                    prim: h.prim,
                    u: h.u,
                    v: h.v,
                });
            });
    }

    /// Whether each of `rays` is blocked within its range, into `blocked`.
    pub fn occluded_batch(&self, rays: &[Ray], blocked: &mut [bool]) {
        assert_eq!(rays.len(), blocked.len(), "one answer slot per ray");
        let Some(m) = self.sole_world_mesh() else {
            for (b, ray) in blocked.iter_mut().zip(rays) {
                *b = self.occluded(ray);
            }
            return;
        };
        m.accel()
            .occluded_batch(&m.mesh, rays, BatchTraversal::Exact, &mut |i, b| {
                blocked[i] = b
            });
    }

    /// The mesh of a scene whose only object is a static mesh in world space: its rays need
    /// neither a top level nor a change of frame.
    fn sole_world_mesh(&self) -> Option<&SharedMesh> {
        match self.objects.as_slice() {
            [Object {
                shape:
                    Shape::Mesh {
                        mesh,
                        to_world: None,
                    },
                motion: Object::STATIC,
                ..
            }] => Some(&self.meshes[*mesh as usize]),
            _ => None,
        }
    }
}
