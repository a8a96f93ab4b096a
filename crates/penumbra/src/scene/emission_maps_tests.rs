//! Textured emitters against closed forms: a square light whose emission map has two
//! colours, one per half, lights a point as two constant half-squares do (Arvo's polygon
//! irradiance), by light sampling, by BSDF sampling and through the path tracer with NEE
//! off, on and MIS.

use super::*;
use crate::format::test_scene::{load_str, ParseOptions};
use crate::integrator::lighting::{emitted, light_candidate, ShadingPoint};
use crate::light::polygon_irradiance;
use crate::math::{Ray, Vec2, Vec3};
use crate::sampling::warp::cosine_hemisphere;
use crate::sampling::Pcg32;
use crate::scene::sphere_uv;
use crate::texture::Checkerboard;
use crate::{render, RenderOptions};
use std::f32::consts::PI;

/// Radiance of the map's left half (u < 1/2, x < 0) and right half.
const LEFT: Vec3 = Vec3::new(4.0, 1.0, 0.5);
const RIGHT: Vec3 = Vec3::new(0.5, 2.0, 1.0);
/// Height of the light, the square [-1, 1]^2 facing down.
const HEIGHT: f32 = 1.0;

/// A floor of reflectance 1/2 at z = 0 under the textured square light, seen from above by
/// `camera` with the `integrator` lines.
fn scene_text(integrator: &str) -> String {
    format!(
        "size 8 8\ncamera 0 0 0.9 0 0 0 0 1 0 20\nambient 0 0 0\n{integrator}\
         diffuse 0.5 0.5 0.5\nvertex -9 -9 0\nvertex 9 -9 0\nvertex 9 9 0\nvertex -9 9 0\n\
         tri 0 1 2\ntri 0 2 3\n\
         checkerboard glow {} {} {} {} {} {} 2 1\nemissionmap glow\ndiffuse 0 0 0\n\
         vertextex -1 -1 {HEIGHT} 0 0\nvertextex 1 -1 {HEIGHT} 1 0\n\
         vertextex 1 1 {HEIGHT} 1 1\nvertextex -1 1 {HEIGHT} 0 1\n\
         tritex 0 2 1\ntritex 0 3 2\n",
        LEFT.x, LEFT.y, LEFT.z, RIGHT.x, RIGHT.y, RIGHT.z
    )
}

fn scene(integrator: &str) -> Scene {
    load_str(
        "glow.test",
        &scene_text(integrator),
        ParseOptions { strict: true },
    )
    .unwrap()
    .scene
}

/// Irradiance at floor point `p` (normal +z) from the two halves, each of constant radiance.
fn closed_form(p: Vec3) -> Vec3 {
    let half = |x0: f32, x1: f32| {
        let v = [
            Vec3::new(x0, -1.0, HEIGHT),
            Vec3::new(x1, -1.0, HEIGHT),
            Vec3::new(x1, 1.0, HEIGHT),
            Vec3::new(x0, 1.0, HEIGHT),
        ];
        polygon_irradiance(&v, p, Vec3::Z)
    };
    LEFT * half(-1.0, 0.0) + RIGHT * half(0.0, 1.0)
}

/// The floor's shading point at `(x, y)`, as a ray from above finds it.
fn floor_point(scene: &Scene, x: f32, y: f32) -> ShadingPoint {
    let ray = Ray::new(Vec3::new(x, y, 0.5), -Vec3::Z);
    let hit = scene.intersect(&ray).expect("the floor");
    ShadingPoint::new(&scene.surface(&ray, &hit), &ray)
}

fn close(got: Vec3, want: Vec3, tol: f32) -> bool {
    ((got - want).abs() / want).max_element() < tol
}

#[test]
fn emitters_take_the_maps_value_at_each_point_and_its_mean_as_power() {
    let scene = scene("");
    assert_eq!(scene.emitters.len(), 2);
    assert!(scene.has_textured_emitters());
    // The lanes sample constant emitters only.
    assert!(!scene.emitters_planar());
    for (i, e) in scene.emitters.iter().enumerate() {
        assert!(e.is_textured());
        assert!(Emitter::faces(e.normal, -Vec3::Z));
        // Each triangle of the square holds a quarter of one half and three quarters of
        // the other; the power is the mean of 36 filtered lookups, near that.
        let (a, b) = match i {
            0 => (0.25, 0.75),
            _ => (0.75, 0.25),
        };
        let want = LEFT * a + RIGHT * b;
        assert!(
            close(e.radiance, want, 0.1),
            "{i}: {} vs {want}",
            e.radiance
        );
    }
    // Points on either side of the seam read their half's texel.
    assert_eq!(
        scene.emitter_radiance(0, Vec3::new(-0.1, -0.5, HEIGHT)),
        LEFT
    );
    assert_eq!(
        scene.emitter_radiance(0, Vec3::new(0.1, -0.5, HEIGHT)),
        RIGHT
    );
    assert_eq!(
        scene.emitter_radiance(1, Vec3::new(-0.1, 0.5, HEIGHT)),
        LEFT
    );
    assert_eq!(
        scene.emitted_toward(1, Vec3::new(0.1, 0.5, HEIGHT), -Vec3::Z, Vec3::Z),
        Vec3::ZERO,
        "nothing behind"
    );
}

#[test]
fn light_and_bsdf_sampling_of_a_two_colour_light_match_the_closed_form() {
    let scene = scene("");
    let mut rng = Pcg32::new(3, 7);
    for (x, y) in [(0.0f32, 0.0f32), (-0.6, 0.3), (1.4, -0.2)] {
        let sp = floor_point(&scene, x, y);
        let want = closed_form(sp.p);
        let n = 200_000;
        // Light sampling: both triangles, each by area.
        let mut nee = Vec3::ZERO;
        for _ in 0..n {
            for i in 0..scene.emitters.len() {
                let u = Vec2::new(rng.next_f32(), rng.next_f32());
                if let Some((s, shadow)) = light_candidate(&sp, &scene, i, u, false) {
                    assert!(!scene.occluded(&shadow));
                    nee += s.radiance * (sp.n.dot(s.wi) / s.pdf);
                }
            }
        }
        let nee = nee / n as f32;
        // BSDF sampling: cosine-weighted directions, E = pi * mean radiance seen.
        let mut seen = Vec3::ZERO;
        for _ in 0..n {
            let d = cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
            let ray = sp.spawn(d);
            if let Some(hit) = scene.intersect(&ray) {
                seen += emitted(&scene, &scene.surface(&ray, &hit), &ray);
            }
        }
        let bsdf = seen * (PI / n as f32);
        assert!(close(nee, want, 0.01), "({x}, {y}) NEE {nee} vs {want}");
        assert!(close(bsdf, want, 0.02), "({x}, {y}) BSDF {bsdf} vs {want}");
    }
}

#[test]
fn the_path_tracer_and_direct_agree_under_a_textured_light_for_every_nee() {
    // One bounce off the floor: each pixel is 0.5 / pi times the irradiance there. The
    // centre's four pixels straddle the origin, where the closed form's odd part cancels.
    let options = RenderOptions {
        threads: Some(2),
        spp: Some(256),
        ..RenderOptions::default()
    };
    let want = closed_form(Vec3::ZERO) * (0.5 / PI);
    let mut means = Vec::new();
    for integrator in [
        "integrator pathtracer\nmaxdepth 1\nnexteventestimation off\n",
        "integrator pathtracer\nmaxdepth 1\nnexteventestimation on\n",
        "integrator pathtracer\nmaxdepth 1\nnexteventestimation mis\n",
        "integrator direct\nlightsamples 4\n",
    ] {
        let img = render(&scene(integrator), &options, &|_, _| {}, None)
            .unwrap()
            .0;
        let at = |x: usize, y: usize| img.pixels[y * img.width as usize + x];
        let centre = (at(3, 3) + at(4, 3) + at(3, 4) + at(4, 4)) / 4.0;
        assert!(
            close(centre, want, 0.03),
            "{integrator}: {centre} vs {want}"
        );
        means.push(img.pixels.iter().copied().sum::<Vec3>() / img.pixels.len() as f32);
    }
    for m in &means[1..] {
        assert!(close(*m, means[0], 0.02), "{m} vs {}", means[0]);
    }
}

#[test]
fn a_textured_sphere_light_reads_its_natural_uv_and_emits_the_maps_mean() {
    let text = "size 4 4\ncamera 0 0 5 0 0 0 0 1 0 40\n\
                checkerboard glow 3 3 3 1 1 1 2 1\nemissionmap glow\nsphere 0 0 0 1\n";
    let scene = load_str("s.test", text, ParseOptions { strict: true })
        .unwrap()
        .scene;
    let e = &scene.emitters[0];
    assert!(e.is_textured());
    assert_eq!(e.radiance, Vec3::splat(2.0), "the map's overall mean");
    let board = Checkerboard {
        even: Vec3::splat(3.0),
        odd: Vec3::ONE,
        scale: Vec2::new(2.0, 1.0),
    };
    for d in [
        Vec3::new(0.3, 0.2, 1.0),
        Vec3::new(-0.4, -0.5, -0.2),
        Vec3::X,
    ] {
        let d = d.normalize();
        let want = board
            .eval(sphere_uv(d), crate::texture::Footprint::POINT)
            .truncate();
        assert_eq!(scene.emitter_radiance(0, d), want, "{d}");
    }
}
