//! Every accelerator against brute force on real and procedural meshes, and the speed-ups
//! (instancing, lazy building, shadow cache, adaptive depth) against the plain render.

use penumbra::accel::AccelKind;
use penumbra::format::test_scene::{load_str, ParseOptions};
use penumbra::geometry::procedural::{displaced_sphere, incoherent_rays, primary_rays};
use penumbra::geometry::{MeshAccel, TriangleMesh, TriangleRay};
use penumbra::math::Ray;
use penumbra::test_support::shared_path;
use penumbra::{render, Image, RenderOptions, Scene};
use std::path::PathBuf;

fn model(rel: &str) -> Option<TriangleMesh> {
    let p = shared_path(env!("CARGO_MANIFEST_DIR"), &format!("models/{rel}"))?;
    let d = penumbra::format::mesh::load(&p).unwrap();
    TriangleMesh::new(d.positions, d.triangles)
}

/// Brute force over all triangles with the same watertight test.
fn brute(mesh: &TriangleMesh, ray: &Ray) -> Option<(f32, u32)> {
    let pre = TriangleRay::new(ray);
    let mut best: Option<(f32, u32)> = None;
    for i in 0..mesh.len() as u32 {
        if let Some((t, _, _)) =
            mesh.triangle(i)
                .intersect(&pre, ray.t_min, best.map_or(ray.t_max, |b| b.0))
        {
            best = Some((t, i));
        }
    }
    best
}

fn check_all_kinds(name: &str, mesh: &TriangleMesh, rays: &[Ray]) {
    let want: Vec<Option<(f32, u32)>> = rays.iter().map(|r| brute(mesh, r)).collect();
    for kind in AccelKind::ALL {
        let accel = MeshAccel::build(mesh, kind);
        for (k, (ray, w)) in rays.iter().zip(&want).enumerate() {
            let got = accel.intersect(mesh, ray);
            assert_eq!(
                got.map(|h| h.t),
                w.map(|w| w.0),
                "{name} {kind:?} ray {k}: t"
            );
            if let (Some(g), Some(w)) = (got, w) {
                // Equal t and either the same triangle or an exact tie on another one.
                let pre = TriangleRay::new(ray);
                let own = mesh
                    .triangle(g.prim)
                    .intersect(&pre, ray.t_min, ray.t_max)
                    .map(|h| h.0);
                assert!(
                    g.prim == w.1 || own == Some(w.0),
                    "{name} {kind:?} ray {k}: prim"
                );
            }
            assert_eq!(
                accel.occluded(mesh, ray),
                w.is_some(),
                "{name} {kind:?} ray {k}: any-hit"
            );
        }
    }
}

fn ray_set(mesh: &TriangleMesh, n: usize) -> Vec<Ray> {
    let b = mesh.bounds();
    let mut rays = primary_rays(&b, 24, 24);
    rays.truncate(n / 2);
    rays.extend(incoherent_rays(&b, n / 2, 5));
    // Short rays test the t_max clipping.
    for r in rays.iter_mut().skip(3).step_by(7) {
        r.t_max = 0.05 * b.diagonal().length();
    }
    rays
}

#[test]
fn all_accelerators_match_brute_force_on_a_procedural_mesh() {
    let mesh = displaced_sphere(20, 3);
    check_all_kinds("displaced sphere", &mesh, &ray_set(&mesh, 600));
}

#[test]
fn all_accelerators_match_brute_force_on_real_meshes() {
    for rel in [
        "bunny/bunny.obj",
        "teapot/teapot.obj",
        "cornell-box/CornellBox-Original.obj",
    ] {
        let Some(mesh) = model(rel) else { continue };
        check_all_kinds(rel, &mesh, &ray_set(&mesh, 300));
    }
}

fn scene(text: &str) -> Scene {
    load_str(
        &format!("{}/x.test", env!("CARGO_MANIFEST_DIR")),
        text,
        ParseOptions { strict: true },
    )
    .unwrap()
    .scene
}

fn image(s: &Scene) -> Image {
    render(s, &RenderOptions::default(), &|_, _| {}, None)
        .unwrap()
        .0
}

const HEADER: &str =
    "size 48 36\ncamera 0 -6 4 0 0 0 0 0 1 45\npoint 2 -3 5 1 1 1\ndirectional 0 -1 1 .3 .3 .3\n\
                      ambient .05 .05 .05\ndiffuse .6 .5 .4\nspecular .3 .3 .3\nshininess 20\n";

#[test]
fn every_accelerator_renders_the_same_course_like_scene() {
    let body = "vertex -1 -1 0\nvertex 1 -1 0\nvertex 1 1 0\nvertex -1 1 0\nscale 4 4 1\ntri 0 1 2\ntri 0 2 3\n\
                scale .25 .25 1\nsphere 0 0 1 1\ntranslate 1.5 0 0.5\nscale 1 .5 .5\nsphere 0 0 0 1\n";
    let reference = image(&scene(&format!("{HEADER}accel none\n{body}")));
    for kind in ["bvh", "kdtree", "bsp", "bsp-random", "grid", "octree"] {
        assert!(
            image(&scene(&format!("{HEADER}accel {kind}\n{body}"))) == reference,
            "accel {kind}"
        );
    }
}

#[test]
fn instanced_mesh_matches_the_same_triangles_declared_in_world_space() {
    // The car mesh placed by `mesh` under a transform, against its triangles transformed by
    // the parser (`tri` under the same transform).
    let obj = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/meshes/car.obj");
    let data = penumbra::format::mesh::load(&obj).unwrap();
    let mut verts = String::new();
    for p in &data.positions {
        verts += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
    }
    let mut tris = String::new();
    for t in &data.triangles {
        tris += &format!("tri {} {} {}\n", t[0], t[1], t[2]);
    }
    let place = "translate 0.3 0 0\nrotate 0 0 1 30\nscale 0.8 0.8 0.8\n";
    let inst = image(&scene(&format!(
        "{HEADER}{place}mesh ../../scenes/meshes/car.obj\n"
    )));
    let flat = image(&scene(&format!("{HEADER}{verts}{place}{tris}")));
    let differ = inst
        .pixels
        .iter()
        .zip(&flat.pixels)
        .filter(|(a, b)| (**a - **b).abs().max_element() > 1e-3)
        .count();
    // Object-space and world-space intersection round differently: allow a few silhouette
    // pixels, not a different picture.
    assert!(differ <= 3, "{differ} pixels differ");
    assert!(
        inst.pixels.iter().filter(|p| p.max_element() > 0.1).count() > 100,
        "the car is in view"
    );
}

#[test]
fn a_mesh_placed_many_times_is_stored_once_and_built_lazily() {
    let mut text = format!("{HEADER}lazybuild on\n");
    for i in 0..50 {
        text += &format!(
            "pushTransform\ntranslate {} 0 0\nmesh ../../scenes/meshes/car.obj\npopTransform\n",
            i * 5
        );
    }
    // A mesh far behind the camera: no ray reaches it, so its structure is never built.
    text += "pushTransform\ntranslate 0 -100 0\nmesh ../../scenes/meshes/../meshes/car.obj\npopTransform\n";
    let s = scene(&text);
    assert_eq!(
        s.meshes.len(),
        3,
        "loose triangles + the car once + the second path"
    );
    assert_eq!(s.counts().instances, 51);
    assert!(
        s.meshes.iter().all(|m| !m.is_built()),
        "nothing built before rendering"
    );
    let img = image(&s);
    assert!(
        s.meshes[1].is_built(),
        "the visible mesh was built on first use"
    );
    assert!(!s.meshes[2].is_built(), "the hidden mesh never was");
    let eager = scene(&text.replace("lazybuild on", "lazybuild off"));
    assert!(eager.meshes[1..].iter().all(|m| m.is_built()));
    assert!(
        image(&eager) == img,
        "lazy and eager builds render the same image"
    );
}

#[test]
fn shadow_cache_and_adaptive_depth_switches() {
    let body = "vertex -1 -1 0\nvertex 1 -1 0\nvertex 1 1 0\nvertex -1 1 0\nscale 4 4 1\ntri 0 1 2\ntri 0 2 3\n\
                scale .25 .25 1\nsphere 0 0 1 1\nsphere 1.2 1.2 0.6 0.5\n";
    let on = image(&scene(&format!("{HEADER}shadowcache on\n{body}")));
    let off = image(&scene(&format!("{HEADER}shadowcache off\n{body}")));
    assert!(on == off, "the shadow cache changes speed, never the image");
    // Facing mirrors of weight 0.5: adaptive depth 0.3 keeps the first bounce (weight 0.5)
    // and cuts the second (0.25): E (1 + 0.5) instead of the series.
    let facing = "size 4 4\ncamera 0 0 1 0 0 0 0 1 0 10\nambient 0 0 0\nemission 0.25 0.25 0.25\n\
                  specular 0.5 0.5 0.5\nvertex -50 -50 0\nvertex 50 -50 0\nvertex 50 50 0\nvertex -50 50 0\n\
                  tri 0 1 2\ntri 0 2 3\ntranslate 0 0 2\ntri 0 2 1\ntri 0 3 2\nmaxdepth 10\n";
    let cut = image(&scene(&format!("adaptivedepth 0.3\n{facing}")));
    assert!(
        (cut.pixels[5].x - 0.25 * 1.5).abs() < 1e-6,
        "{}",
        cut.pixels[5].x
    );
}
