//! Many rays at once through the scene: the path tracer's wavefront asks for every path's
//! next hit, then every shadow ray, as one batch each. The scene's largest static mesh in
//! world space (a room, a Cornell box, a scanned model) takes the batch through the mesh's
//! batch walk ([`crate::geometry::MeshAccel::intersect_batch`], in its exact mode); any other
//! objects (lights, spheres, instances, moving things) are then tested ray by ray through the
//! top level, up to the mesh's hit, or sixteen rays at a time where they are a few static
//! spheres and quad lights (`batch_lanes.rs`). Each ray gets the t that [`Scene::intersect`] gives it
//! alone, and the same answer from [`Scene::occluded`] (where two objects are hit at exactly
//! the same t, either may be reported).

use super::{Object, Scene, SceneHit, Shape, SharedMesh};
use crate::fast_paths::BATCH_MIN_TRIANGLES;
use crate::geometry::BatchTraversal;
use crate::math::{Ray, Vec3};

/// A hit on a triangle of the batch mesh: what the path tracer's vertex of sixteen paths at
/// once gathers for each (`integrator/path/lanes.rs`).
#[derive(Clone, Copy, Debug)]
pub struct BatchTriangle {
    /// The triangle's vertices (world space).
    pub p: [Vec3; 3],
    /// Index into [`Scene::materials`] (may be out of range: black, as [`Scene::material`]).
    pub material: u32,
    /// The emitter the triangle is, if it is one.
    pub emitter: Option<u32>,
    /// The triangle has vertex normals (else its shading normal is the geometric one).
    pub smooth: bool,
}

impl Scene {
    /// The nearest hit of each of `rays` into `hits` (of the same length).
    pub fn intersect_batch(&self, rays: &[Ray], hits: &mut [Option<SceneHit>]) {
        assert_eq!(rays.len(), hits.len(), "one hit slot per ray");
        self.intersect_batch_opaque(rays, hits);
        if self.see_through_any {
            // Rays let through go on one at a time (`transparency.rs`).
            for (hit, ray) in hits.iter_mut().zip(rays) {
                *hit = self.through_see_through(ray, *hit, |r| self.intersect_opaque(r));
            }
        }
    }

    /// [`Scene::intersect_batch`] with every surface taken as opaque.
    fn intersect_batch_opaque(&self, rays: &[Ray], hits: &mut [Option<SceneHit>]) {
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
        if let Some(others) = &self.batch_others {
            return others.nearest(rays, hits);
        }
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
        self.occluded_batch_opaque(rays, blocked);
        if self.see_through_any {
            // The batch does not say what blocked a ray: each blocked one is asked again
            // alone, where a see-through blocker is looked past (`transparency.rs`).
            for (b, ray) in blocked.iter_mut().zip(rays) {
                *b = *b && self.occluded(ray);
            }
        }
    }

    /// [`Scene::occluded_batch`] with every surface taken as opaque.
    fn occluded_batch_opaque(&self, rays: &[Ray], blocked: &mut [bool]) {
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
        if let Some(others) = &self.batch_others {
            return others.blocking(rays, blocked);
        }
        if self.objects.len() > 1 {
            for (b, ray) in blocked.iter_mut().zip(rays) {
                *b = *b || self.occluder_skipping(ray, Some(o)).is_some();
            }
        }
    }

    /// The triangle that `hit` found, if it is a triangle of the batch mesh; its surface is
    /// then what [`Scene::surface`] computes from these vertices (and, where `smooth`, its
    /// vertex normals).
    #[inline]
    pub fn batch_triangle(&self, hit: &SceneHit) -> Option<BatchTriangle> {
        let o = self.batch_object.filter(|&o| o == hit.object)?;
        let m = self.batch_mesh(o);
        Some(BatchTriangle {
            p: m.mesh.triangle(hit.prim).p,
            material: m.material_of(hit.prim, self.objects[o as usize].material),
            emitter: self.emitter_at(o, hit.prim),
            smooth: m
                .mesh
                .normal_indices
                .get(hit.prim as usize)
                .is_some_and(|n| n[0] != u32::MAX),
        })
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
/// change of frame, so a batch of them can be handed to its structure as they are. Meshes
/// below [`BATCH_MIN_TRIANGLES`] stay with the other objects.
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
        .filter(|&(triangles, _)| triangles >= BATCH_MIN_TRIANGLES)
        .map(|(_, o)| o)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::test_scene::{load_str, ParseOptions};
    use crate::math::Vec3;
    use crate::sampling::Pcg32;
    use crate::scene::test_scenes::room;

    /// Rays from inside the room in every direction, some of them short (shadow-ray-like).
    fn rays(n: usize) -> Vec<Ray> {
        let mut rng = Pcg32::new(5, 9);
        let mut f = || rng.next_f32() * 2.0 - 1.0;
        (0..n)
            .map(|k| {
                let o = Vec3::new(f(), f(), f()) * 0.9;
                let d = Vec3::new(f(), f(), f());
                let r = Ray::new(o, d);
                if k % 3 == 0 {
                    Ray { t_max: 0.7, ..r }
                } else {
                    r
                }
            })
            .collect()
    }

    /// Batch answers against the single-ray ones: the same t, and the same object and
    /// primitive unless that primitive is hit at the same t too (a tie).
    fn assert_batches_match(text: &str, batched: bool) {
        let scene = load_str("b.test", text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        assert_eq!(scene.batch_object.is_some(), batched);
        for n in [1, 15, 16, 17, 100, 1000] {
            let rays = rays(n);
            let hit_count = assert_answers_match(&scene, &rays);
            assert!(
                n < 100 || hit_count * 3 >= n,
                "a third of the rays hit something"
            );
        }
    }

    /// [`assert_batches_match`] for `rays` in `scene`; returns how many rays hit something.
    fn assert_answers_match(scene: &Scene, rays: &[Ray]) -> usize {
        let n = rays.len();
        let mut hits = vec![None; n];
        let mut blocked = vec![false; n];
        scene.intersect_batch(rays, &mut hits);
        scene.occluded_batch(rays, &mut blocked);
        let mut hit_count = 0;
        for ((ray, got), b) in rays.iter().zip(&hits).zip(&blocked) {
            let want = scene.intersect(ray);
            assert_eq!(got.map(|h| h.t), want.map(|h| h.t), "{ray:?}");
            if let (Some(g), Some(w)) = (got, want) {
                hit_count += 1;
                let tie = scene.prim_occludes(
                    &Ray {
                        t_max: w.t * 1.000_001,
                        ..*ray
                    },
                    g.object,
                    g.prim,
                );
                assert!((g.object, g.prim) == (w.object, w.prim) || tie);
            }
            assert_eq!(*b, scene.occluded(ray), "{ray:?}");
        }
        hit_count
    }

    /// The repository's car (232 triangles) placed inside the room, as an instance.
    /// The car placed once: merged into the world-space triangles when built (`bake.rs`).
    fn car_placed_once() -> String {
        let obj = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/meshes/car.obj");
        format!("pushTransform\ntranslate 0 -0.7 0\nscale 0.3 0.3 0.3\nmesh {obj}\npopTransform\n")
    }

    /// The car placed twice: two instances of one stored mesh (their rays change frame).
    fn car_instances() -> String {
        let obj = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/meshes/car.obj");
        format!(
            "{}pushTransform\ntranslate 0.4 0.3 -0.2\nrotate 0 1 0 30\nscale 0.2 0.2 0.2\n\
             mesh {obj}\npopTransform\n",
            car_placed_once()
        )
    }

    #[test]
    fn batches_of_one_mesh_match_single_rays() {
        // 18 triangles (streamed in 16-ray packets with AVX-512), then 144 (the tree).
        assert_batches_match(&room("", 1), true);
        assert_batches_match(&room("", 8), true);
    }

    #[test]
    fn batches_of_a_mesh_among_other_objects_match_single_rays() {
        let mut text = room("", 1);
        text.push_str(
            "quadLight -0.2 0.9 -0.2 0 0 0.4 0.4 0 0 3 3 3\nsphere 0.3 -0.6 0 0.3\n\
             sphere -0.3 0.2 0.1 0.2\n",
        );
        text.push_str(&car_instances());
        assert_batches_match(&text, true);
    }

    #[test]
    fn a_mesh_placed_once_joins_the_batch_mesh() {
        let mut text = room("", 1);
        text.push_str(&car_placed_once());
        let scene = load_str("b.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        let c = scene.counts();
        assert_eq!((scene.objects.len(), c.instances, c.merged), (1, 0, 1));
        assert_batches_match(&text, true);
    }

    #[test]
    fn batches_among_spheres_and_quad_lights_match_single_rays() {
        // The other objects go through the lanes (`batch_lanes.rs`): quad lights facing
        // several ways, spheres (one placed by a similarity transform).
        let mut text = room("", 1);
        text.push_str(
            "quadLight -0.2 0.9 -0.2 0 0 0.4 0.4 0 0 3 3 3\n\
             quadLight 0.5 -0.2 0.3 0 0.3 0 0 0 0.3 1 1 1\n\
             sphere 0.3 -0.6 0 0.3\nsphere -0.3 0.2 0.1 0.2\n\
             pushTransform\ntranslate 0.1 0.1 -0.4\nrotate 0 1 0 30\nscale 0.5 0.5 0.5\n\
             sphere 0 0 0 0.3\npopTransform\n",
        );
        assert_batches_match(&text, true);
        // Rays parallel to a light's plane, along its edges, tangent to a sphere and from
        // its centre, in a scene of five objects (a tree at the top level, whose boxes such
        // rays graze).
        let mut text = room("", 1);
        text.push_str(
            "quadLight -0.2 0.9 -0.2 0 0 0.4 0.4 0 0 3 3 3\nsphere 0.3 -0.6 0 0.3\n\
             sphere -0.5 -0.5 -0.5 0.1\nsphere 0.5 0.5 -0.6 0.1\n",
        );
        let scene = load_str("b.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        assert!(
            scene.batch_others.is_some(),
            "the lanes take the other objects"
        );
        let mut rays = Vec::new();
        for o in [
            Vec3::new(0.0, 0.9, 0.0),
            Vec3::new(-0.2, 0.9, -0.2),
            Vec3::new(0.2, 0.9, 0.2),
            Vec3::new(0.2, 0.0, 0.2),
            Vec3::new(-0.2, 0.0, 0.0),
            Vec3::new(0.3, -0.6, 0.0),
            Vec3::new(0.3, -0.3, 0.0),
            Vec3::new(0.0, 0.0, 0.0),
        ] {
            for d in [
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
                -Vec3::X,
                -Vec3::Y,
                -Vec3::Z,
                Vec3::ONE,
            ] {
                rays.push(Ray::new(o, d));
                rays.push(Ray::segment(o, d, 0.25));
            }
        }
        assert!(assert_answers_match(&scene, &rays) > rays.len() / 2);
    }

    #[test]
    fn scenes_without_a_large_world_space_mesh_answer_ray_by_ray() {
        // A mesh instance (its rays change frame) and a sphere; a floor of two triangles.
        let cars = format!(
            "size 8 8\ncamera 0 0 2.5 0 0 0 0 1 0 50\n{}sphere 0.5 0.5 0 0.3\nsphere 0 0 0 5\n",
            car_instances()
        );
        assert_batches_match(&cars, false);
        let floor = "size 8 8\ncamera 0 0 2.5 0 0 0 0 1 0 50\nvertex -1 -1 -1\nvertex 1 -1 -1\n\
                     vertex 1 -1 1\nvertex -1 -1 1\ntri 0 1 2\ntri 0 2 3\n\
                     sphere 0 0 0 0.8\nsphere 0 0 0 5\n";
        assert_batches_match(floor, false);
    }

    /// A scene of `triangles` separate triangles on a line and `spheres` spheres beside them.
    fn triangles_and_spheres(triangles: usize, spheres: usize) -> Scene {
        let mut text = String::from("size 8 8\ncamera 0 0 5 0 0 0 0 1 0 50\n");
        for k in 0..triangles {
            let x = k as f32 * 0.3 - 1.0;
            text += &format!(
                "vertex {x} -1 0\nvertex {} -1 0\nvertex {x} -0.7 0\n",
                x + 0.2
            );
            text += &format!("tri {} {} {}\n", 3 * k, 3 * k + 1, 3 * k + 2);
        }
        for k in 0..spheres {
            text += &format!("sphere {} 0.5 0 0.1\n", k as f32 * 0.25 - 1.0);
        }
        load_str("b.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene
    }

    #[test]
    fn meshes_take_the_batch_walk_from_the_minimum_size() {
        let n = BATCH_MIN_TRIANGLES;
        assert!(triangles_and_spheres(n - 1, 0).batch_object.is_none());
        assert!(triangles_and_spheres(n, 0).batch_object.is_some());
    }

    #[test]
    fn up_to_the_most_lane_objects_go_through_the_lanes() {
        let n = crate::fast_paths::LANE_OBJECTS_MAX;
        let at_most = triangles_and_spheres(BATCH_MIN_TRIANGLES, n);
        assert!(at_most.batch_others.is_some());
        let more = triangles_and_spheres(BATCH_MIN_TRIANGLES, n + 1);
        assert!(more.batch_object.is_some() && more.batch_others.is_none());
        for scene in [at_most, more] {
            assert_answers_match(&scene, &rays(200));
        }
    }
}
