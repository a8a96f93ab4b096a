//! Many rays at once through the scene: the path tracer's wavefront asks for every path's
//! next hit, then every shadow ray, as one batch each. The scene's largest static mesh in
//! world space (a room, a Cornell box, a scanned model) takes the batch through the mesh's
//! batch walk ([`crate::geometry::MeshAccel::intersect_batch`], in its exact mode); any other
//! objects (lights, spheres, instances, moving things) are then tested ray by ray through the
//! top level, up to the mesh's hit. Each ray gets the t that [`Scene::intersect`] gives it
//! alone, and the same answer from [`Scene::occluded`] (where two objects are hit at exactly
//! the same t, either may be reported).

use super::{Object, Scene, SceneHit, Shape, SharedMesh};
use crate::geometry::BatchTraversal;
use crate::math::Ray;

impl Scene {
    /// The nearest hit of each of `rays` into `hits` (of the same length).
    pub fn intersect_batch(&self, rays: &[Ray], hits: &mut [Option<SceneHit>]) {
        assert_eq!(rays.len(), hits.len(), "one hit slot per ray");
        let Some(o) = self.batch_object else {
            for (hit, ray) in hits.iter_mut().zip(rays) {
                *hit = self.intersect(ray);
            }
            return;
        };
        let m = self.batch_mesh(o);
        m.accel()
            .intersect_batch(&m.mesh, rays, BatchTraversal::Exact, &mut |i, hit| {
                hits[i] = hit
                    .filter(|h| h.t < rays[i].t_max)
                    .map(|h| SceneHit::on(o, h));
            });
        if self.objects.len() > 1 {
            for (hit, ray) in hits.iter_mut().zip(rays) {
                let before = Ray {
                    t_max: hit.map_or(ray.t_max, |h| h.t),
                    ..*ray
                };
                if let Some(nearer) = self.intersect_skipping(&before, Some(o)) {
                    *hit = Some(nearer);
                }
            }
        }
    }

    /// Whether each of `rays` is blocked within its range, into `blocked`.
    pub fn occluded_batch(&self, rays: &[Ray], blocked: &mut [bool]) {
        assert_eq!(rays.len(), blocked.len(), "one answer slot per ray");
        let Some(o) = self.batch_object else {
            for (b, ray) in blocked.iter_mut().zip(rays) {
                *b = self.occluded(ray);
            }
            return;
        };
        let m = self.batch_mesh(o);
        m.accel()
            .occluded_batch(&m.mesh, rays, BatchTraversal::Exact, &mut |i, b| {
                blocked[i] = b
            });
        if self.objects.len() > 1 {
            for (b, ray) in blocked.iter_mut().zip(rays) {
                *b = *b || self.occluder_skipping(ray, Some(o)).is_some();
            }
        }
    }

    /// The mesh of the batch object `o`.
    fn batch_mesh(&self, o: u32) -> &SharedMesh {
        match self.objects[o as usize].shape {
            Shape::Mesh { mesh, .. } => &self.meshes[mesh as usize],
            _ => unreachable!("batch objects are meshes"),
        }
    }
}

/// Of `objects`, the static mesh in world space with the most triangles: its rays need no
/// change of frame, so a batch of them can be handed to its structure as they are.
pub(super) fn batch_object(objects: &[Object], meshes: &[SharedMesh]) -> Option<u32> {
    (0..objects.len() as u32)
        .filter_map(|o| match objects[o as usize] {
            Object {
                shape:
                    Shape::Mesh {
                        mesh,
                        to_world: None,
                    },
                motion: Object::STATIC,
                ..
            } => Some((meshes[mesh as usize].mesh.len(), o)),
            _ => None,
        })
        .max()
        .map(|(_, o)| o)
}
