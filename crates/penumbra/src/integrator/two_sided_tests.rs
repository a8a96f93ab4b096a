//! Two-sided area lights (`twosided on`, pbrt-v4's `twosided`) through every integrator: a
//! square light's back lights a Lambertian plane as its front does (Arvo's closed form),
//! under light sampling, BSDF sampling and both with MIS, by power and through the light
//! BVH; a one-sided light's back lights nothing; and a two-sided light's front gives the
//! very image a one-sided one does, through the wavefront's lanes.

use super::{Integrator, TraceContext};
use crate::format::test_scene::{parse, ParseOptions};
use crate::math::{Ray, Vec3};
use crate::sampling::{Sampler, SamplerKind};
use crate::{render, RenderOptions, Scene};
use std::f64::consts::PI;

fn scene(text: &str) -> Scene {
    parse("two_sided.test", text, ParseOptions { strict: true })
        .unwrap()
        .builder
        .build()
        .unwrap()
}

/// Integrators and settings under which the plane's direct light converges to the closed
/// form: light sampling, MIS, BSDF sampling alone, `direct` and `analyticdirect`.
const INTEGRATORS: [&str; 5] = [
    "integrator pathtracer\nmaxdepth 1\nnexteventestimation on\n",
    "integrator pathtracer\nmaxdepth 1\nnexteventestimation mis\nimportancesampling brdf\n",
    "integrator pathtracer\nmaxdepth 1\nnexteventestimation off\nimportancesampling cosine\n",
    "integrator direct\nlightsamples 4\n",
    "integrator analyticdirect\n",
];

/// The albedo of the plane.
const ALBEDO: f64 = 0.5;
/// Half the square light's side.
const HALF: f64 = 0.5;
/// The square light's height above the plane.
const HEIGHT: f64 = 1.0;
/// The square light's radiance.
const RADIANCE: f64 = 2.0;

/// The plane z = 0 (facing +z) under a square light at z = [`HEIGHT`], wound so that its
/// front faces up (away from the plane) or down, emitting from both sides or not.
fn plane_under_light(settings: &str, front_up: bool, two_sided: bool) -> String {
    let (a, h) = (HALF, HEIGHT);
    let tris = if front_up {
        "tri 4 5 6\ntri 4 6 7\n"
    } else {
        "tri 4 6 5\ntri 4 7 6\n"
    };
    let sides = if two_sided { "on" } else { "off" };
    format!(
        "size 4 4\ncamera 0 -3 3 0 0 0 0 0 1 45\n{settings}ambient 0 0 0\n\
         diffuse {ALBEDO} {ALBEDO} {ALBEDO}\nvertex -10 -10 0\nvertex 10 -10 0\n\
         vertex 10 10 0\nvertex -10 10 0\ntri 0 1 2\ntri 0 2 3\n\
         diffuse 0 0 0\nemission {RADIANCE} {RADIANCE} {RADIANCE}\ntwosided {sides}\n\
         vertex -{a} -{a} {h}\nvertex {a} -{a} {h}\nvertex {a} {a} {h}\nvertex -{a} {a} {h}\n\
         {tris}"
    )
}

/// A ray in low from the side onto the plane's origin, clear of the light.
fn onto_origin() -> Ray {
    Ray::new(Vec3::new(3.0, -1.0, 0.2), Vec3::new(-3.0, 1.0, -0.2))
}

/// The radiance the plane's origin reflects under the light's emitting side: albedo / pi
/// times its irradiance L E, E the square's form factor times pi (four rectangles with a
/// corner above the point: E = 1/2 sum (x / r atan(y / r) + y / r atan(x / r)),
/// r = sqrt(x^2 + h^2)).
fn closed_form() -> f64 {
    let r = (HALF * HALF + HEIGHT * HEIGHT).sqrt();
    let corner = 2.0 * HALF / r * (HALF / r).atan();
    let irradiance = 4.0 * 0.5 * corner;
    ALBEDO / PI * RADIANCE * irradiance
}

/// The mean and standard error of `n` samples of the red radiance along `ray`.
fn estimate(scene: &Scene, ray: &Ray, n: u32) -> (f64, f64) {
    let integrator = Integrator::for_scene(scene).unwrap();
    let mut ctx = TraceContext::new(scene);
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for i in 0..n {
        ctx.sampler = Sampler::new(SamplerKind::Stratified, 7, i, 3);
        let l = integrator.radiance(scene, ray, &mut ctx).x as f64;
        sum += l;
        sum2 += l * l;
    }
    let mean = sum / n as f64;
    let var = (sum2 / n as f64 - mean * mean).max(0.0);
    (mean, (var / n as f64).sqrt())
}

#[test]
fn a_two_sided_light_lights_from_its_back_as_from_its_front() {
    let want = closed_form();
    for selection in ["lightselection power\n", "lightselection bvh\n"] {
        for integrator in INTEGRATORS {
            let settings = format!("{integrator}{selection}");
            for (front_up, two_sided) in [(true, true), (false, true), (false, false)] {
                let s = scene(&plane_under_light(&settings, front_up, two_sided));
                assert_eq!(s.emitters.len(), 2);
                assert!(s.emitters.iter().all(|e| e.two_sided == two_sided));
                let (got, se) = estimate(&s, &onto_origin(), 4096);
                let what = format!("{settings} front up {front_up}, two-sided {two_sided}");
                assert!(
                    (got - want).abs() <= 4.0 * se + 1e-4 * want,
                    "{what}: {got} +- {se} against {want}"
                );
            }
            // A one-sided light's back sends nothing, whichever way it is found.
            let s = scene(&plane_under_light(&settings, true, false));
            let (got, _) = estimate(&s, &onto_origin(), 256);
            assert_eq!(got, 0.0, "{settings}: the back of a one-sided light");
        }
    }
}

#[test]
fn a_two_sided_light_has_twice_the_power_and_a_cone_of_every_direction() {
    let one = scene(&plane_under_light("", false, false));
    let two = scene(&plane_under_light("", false, true));
    for (a, b) in one.emitters.iter().zip(&two.emitters) {
        let (pa, pb) = (
            crate::light::emitter_power(a),
            crate::light::emitter_power(b),
        );
        assert!((pb - 2.0 * pa).abs() < 1e-9 * pa, "{pa} {pb}");
        let bounds = crate::light::LightBounds::of_emitter(b, pb as f32);
        assert_eq!(bounds.cos_o, -1.0);
        // The light BVH's importance of the light for the plane's origin below its front
        // (one-sided, facing down) and below its back (two-sided, facing up) is positive.
        assert!(bounds.importance(Vec3::ZERO, Vec3::Z) > 0.0);
    }
    // The camera sees a two-sided light's back, and a one-sided one's back is black.
    let up = Ray::new(Vec3::new(0.1, 0.1, 0.0), Vec3::Z);
    for (two_sided, want) in [(true, RADIANCE as f32), (false, 0.0)] {
        let s = scene(&plane_under_light(INTEGRATORS[0], true, two_sided));
        let (got, _) = estimate(&s, &up, 4);
        assert_eq!(got as f32, want, "two-sided {two_sided}");
    }
}

/// The image of `scene` at `spp` samples per pixel.
fn image(scene: &Scene, spp: u32) -> Vec<Vec3> {
    let options = RenderOptions {
        threads: Some(2),
        spp: Some(spp),
        ..RenderOptions::default()
    };
    render(scene, &options, &|_, _| {}, None).unwrap().0.pixels
}

#[test]
fn a_two_sided_light_seen_from_its_front_renders_the_one_sided_image() {
    // Three bounces under MIS on a floor of eight triangles (the batch mesh, which the
    // lanes take for one-sided lights and leave to the scalar vertex for two-sided ones):
    // the same light facing down gives the same image bit for bit, one- or two-sided, and
    // turned to face up, two-sided, the same image up to noise.
    let base = "size 16 12\ncamera 0 -4 3 0 0 0.5 0 0 1 40\nintegrator pathtracer\n\
                maxdepth 3\nnexteventestimation mis\nimportancesampling brdf\nambient 0 0 0\n\
                diffuse 0.6 0.6 0.6\nbox -0.5 -0.5 0 0.5 0.5 1\n\
                vertex -4 -4 0\nvertex 0 -4 0\nvertex 4 -4 0\nvertex -4 0 0\nvertex 0 0 0\n\
                vertex 4 0 0\nvertex -4 4 0\nvertex 0 4 0\nvertex 4 4 0\n\
                tri 0 1 4\ntri 0 4 3\ntri 1 2 5\ntri 1 5 4\ntri 3 4 7\ntri 3 7 6\n\
                tri 4 5 8\ntri 4 8 7\ndiffuse 0 0 0\nemission 4 4 4\n\
                vertex -0.5 -0.5 3\nvertex 0.5 -0.5 3\nvertex 0.5 0.5 3\nvertex -0.5 0.5 3\n";
    let light = |front_up: bool, two_sided: bool| {
        let sides = if two_sided { "on" } else { "off" };
        let tris = if front_up {
            "tri 9 10 11\ntri 9 11 12\n"
        } else {
            "tri 9 11 10\ntri 9 12 11\n"
        };
        scene(&format!("{base}twosided {sides}\n{tris}"))
    };
    let one_sided = light(false, false);
    let floor = Ray::new(Vec3::new(1.3, -3.0, 2.0), Vec3::new(0.0, 4.0, -2.0));
    assert!(one_sided
        .batch_triangle(&one_sided.intersect(&floor).unwrap())
        .is_some());
    let reference = image(&one_sided, 16);
    assert_eq!(image(&light(false, true), 16), reference);
    let luminance = |img: &[Vec3]| img.iter().map(|c| c.x as f64).sum::<f64>() / img.len() as f64;
    let (a, b) = (
        luminance(&reference),
        luminance(&image(&light(true, true), 16)),
    );
    assert!(a > 0.01, "the floor is lit: {a}");
    assert!((a - b).abs() < 0.05 * a, "front down {a}, back down {b}");
}
