//! Point, spot and directional lights through every integrator, against closed forms: a
//! Lambertian plane under each (exact where the light is the only one: a delta light's
//! sample has no noise), a shadow, the `pbr` and rough dielectric vertices, and a point
//! light beside an area light under MIS, against each alone.

use super::{Integrator, TraceContext};
use crate::format::test_scene::{parse, ParseOptions};
use crate::math::{Ray, Vec3};
use crate::sampling::{Sampler, SamplerKind};
use crate::{render, RenderOptions, Scene};
use std::f64::consts::PI;

fn scene(text: &str) -> Scene {
    parse("punctual.test", text, ParseOptions { strict: true })
        .unwrap()
        .builder
        .build()
        .unwrap()
}

/// The radiance the scene's integrator finds along `ray` (one sample: the lights of these
/// scenes leave no noise).
fn radiance(scene: &Scene, ray: &Ray) -> Vec3 {
    let integrator = Integrator::for_scene(scene).unwrap();
    let mut ctx = TraceContext::new(scene);
    ctx.sampler = Sampler::new(SamplerKind::Stratified, 3, 0, 1);
    integrator.radiance(scene, ray, &mut ctx)
}

/// The integrators that the closed forms hold for: the path tracer with one bounce under
/// both kinds of light sampling, `direct` and `analyticdirect`.
const MONTE_CARLO: [&str; 4] = [
    "integrator pathtracer\nmaxdepth 1\nnexteventestimation on\n",
    "integrator pathtracer\nmaxdepth 1\nnexteventestimation mis\nimportancesampling brdf\n",
    "integrator direct\nlightsamples 4\n",
    "integrator analyticdirect\n",
];

/// The albedo of the plane.
const ALBEDO: [f64; 3] = [0.5, 0.4, 0.3];

/// A 20 x 20 Lambertian plane at z = 0 facing +z, of albedo [`ALBEDO`], after `lights`.
fn plane(integrator: &str, lights: &str) -> String {
    format!(
        "size 4 4\ncamera 0 -3 3 0 0 0 0 0 1 45\n{integrator}{lights}\nambient 0 0 0\n\
         diffuse 0.5 0.4 0.3\nvertex -10 -10 0\nvertex 10 -10 0\nvertex 10 10 0\n\
         vertex -10 10 0\ntri 0 1 2\ntri 0 2 3\n"
    )
}

/// A ray from above onto the plane's point (x, y, 0).
fn onto(x: f32, y: f32) -> Ray {
    Ray::new(Vec3::new(x + 0.3, y - 0.2, 2.0), Vec3::new(-0.3, 0.2, -2.0))
}

/// Asserts `got` is `want` (per channel) to within f32 rounding.
fn assert_close(got: Vec3, want: [f64; 3], what: &str) {
    for c in 0..3 {
        let (g, w) = (got[c] as f64, want[c]);
        assert!(
            (g - w).abs() <= 2e-5 * w.abs() + 1e-9,
            "{what}: {got} against {want:?}"
        );
    }
}

#[test]
fn a_point_light_over_a_lambertian_plane_gives_a_i_over_pi_h_squared() {
    let (h, i) = (1.5f64, 2.0f64);
    let light = format!("attenuation 0 0 1\npoint 0 0 {h} {i} {i} {i}");
    let want = ALBEDO.map(|a| a * i / (PI * h * h));
    for integrator in MONTE_CARLO {
        let s = scene(&plane(integrator, &light));
        assert_close(radiance(&s, &onto(0.0, 0.0)), want, integrator);
    }
    // Without light sampling no scattered ray can find it.
    let s = scene(&plane(
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation off\n",
        &light,
    ));
    assert_eq!(radiance(&s, &onto(0.0, 0.0)), Vec3::ZERO);
}

#[test]
fn a_spot_lights_the_plane_by_its_falloff_inside_between_and_outside_its_cones() {
    // Down from height h, cones of 20 and 40 degrees: points on the plane at 10 (inside),
    // 30 (between) and 50 degrees (outside) from the axis.
    let (h, i, inner, outer) = (2.0f64, 3.0f64, 20f64, 40f64);
    let light = format!("spot 0 0 {h} 0 0 -1 {i} {i} {i} {inner} {outer}");
    let (cos_inner, cos_outer) = (inner.to_radians().cos(), outer.to_radians().cos());
    for theta in [10f64, 30.0, 50.0] {
        let cos = theta.to_radians().cos();
        // KHR_lights_punctual's: 1 inside, t^2 between, 0 outside.
        let t = ((cos - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
        let falloff = t * t;
        let band = if theta < inner {
            falloff == 1.0
        } else if theta < outer {
            falloff > 0.1 && falloff < 0.9
        } else {
            falloff == 0.0
        };
        assert!(band, "{theta}: {falloff}");
        // Irradiance I falloff cos / r^2, r = h / cos.
        let e = i * falloff * cos * cos * cos / (h * h);
        let p = onto((h * theta.to_radians().tan()) as f32, 0.0);
        for integrator in MONTE_CARLO {
            let s = scene(&plane(integrator, &light));
            let what = format!("{integrator} at {theta} degrees");
            assert_close(radiance(&s, &p), ALBEDO.map(|a| a * e / PI), &what);
        }
        // The course's shading has no 1/pi: kd E.
        let s = scene(&plane("integrator raytracer\n", &light));
        let what = format!("raytracer at {theta} degrees");
        assert_close(radiance(&s, &p), ALBEDO.map(|a| a * e), &what);
    }
}

#[test]
fn a_smoothstep_spot_lights_the_plane_by_pbrt_v4_s_falloff() {
    // pbrt-v4's spot (`SpotLight::I`): I smoothstep(cos theta) with edges cos 40 and cos 20
    // degrees, 3 t^2 - 2 t^3 of the band position t; points at 10, 25, 30, 35 and 50 degrees.
    let (h, i, inner, outer) = (2.0f64, 3.0f64, 20f64, 40f64);
    let (cos_inner, cos_outer) = (inner.to_radians().cos(), outer.to_radians().cos());
    let spot = crate::light::Light::spot_degrees(
        Vec3::new(0.0, 0.0, h as f32),
        -Vec3::Z,
        Vec3::splat(i as f32),
        inner as f32,
        outer as f32,
    )
    .unwrap()
    .with_spot_falloff(crate::light::SpotFalloff::Smoothstep);
    for theta in [10f64, 25.0, 30.0, 35.0, 50.0] {
        let cos = theta.to_radians().cos();
        let t = ((cos - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
        let falloff = t * t * (3.0 - 2.0 * t);
        let e = i * falloff * cos * cos * cos / (h * h);
        let p = onto((h * theta.to_radians().tan()) as f32, 0.0);
        for integrator in MONTE_CARLO {
            let mut b = parse(
                "punctual.test",
                &plane(integrator, ""),
                ParseOptions { strict: true },
            )
            .unwrap()
            .builder;
            b.light(spot).unwrap();
            let s = b.build().unwrap();
            let what = format!("{integrator} at {theta} degrees");
            assert_close(radiance(&s, &p), ALBEDO.map(|a| a * e / PI), &what);
        }
    }
}

#[test]
fn a_directional_light_lights_a_plane_by_a_e_cos_over_pi() {
    // From 60 degrees off the normal: cos 1/2.
    let e = [2.0f64, 1.5, 1.0];
    let light = format!("directional {} 0 1 {} {} {}", 3f64.sqrt(), e[0], e[1], e[2]);
    let want: [f64; 3] = std::array::from_fn(|c| ALBEDO[c] * e[c] * 0.5 / PI);
    for integrator in MONTE_CARLO {
        let s = scene(&plane(integrator, &light));
        assert_close(radiance(&s, &onto(0.7, -0.4)), want, integrator);
    }
}

#[test]
fn a_point_light_behind_an_occluder_casts_a_shadow() {
    // A sphere halfway between the light and the plane's origin: the origin is in its
    // shadow, (1.5, 0, 0) is not.
    let (h, i) = (2.0f64, 1.0f64);
    let light = format!(
        "attenuation 0 0 1\npoint 0 0 {h} {i} {i} {i}\nambient 0 0 0\ndiffuse 0.5 0.5 0.5\n\
         sphere 0 0 1 0.3"
    );
    // Rays in low from the side, clear of the sphere.
    let onto =
        |x: f32, y: f32| Ray::new(Vec3::new(x + 2.0, y - 2.0, 0.5), Vec3::new(-2.0, 2.0, -0.5));
    let lit = |x: f64| {
        let r2 = x * x + h * h;
        ALBEDO.map(|a| a * i * (h / r2.sqrt()) / (PI * r2))
    };
    for integrator in &MONTE_CARLO[..3] {
        let s = scene(&plane(integrator, &light));
        assert_eq!(radiance(&s, &onto(0.0, 0.0)), Vec3::ZERO, "{integrator}");
        assert_close(radiance(&s, &onto(1.5, 0.0)), lit(1.5), integrator);
    }
    let s = scene(&plane("integrator raytracer\n", &light));
    assert_eq!(radiance(&s, &onto(0.0, 0.0)), Vec3::ZERO);
    // `analyticdirect` has no visibility, as the course defines it.
    let s = scene(&plane(MONTE_CARLO[3], &light));
    assert_close(radiance(&s, &onto(0.0, 0.0)), lit(0.0), "analyticdirect");
}

#[test]
fn pbr_and_rough_dielectric_vertices_take_the_punctual_sample() {
    // Each surface under a point light straight above the hit, and a rough dielectric also
    // under one straight below (light through it): f |cos| I / h^2, with f the material's
    // own, the same under NEE on and MIS (a delta light's weight is 1) and in `direct`.
    let h = 1.5f32;
    let from = Vec3::new(0.0, 0.0, 2.0);
    let ray = Ray::new(from, -from);
    for (material, z) in [
        ("brdf pbr\nmetallic 0.3\nroughness 0.6\n", h),
        ("transmission 1 1 1\nior 1.5\nbrdf ggx\nroughness 0.3\n", h),
        ("transmission 1 1 1\nior 1.5\nbrdf ggx\nroughness 0.3\n", -h),
    ] {
        let light = format!("attenuation 0 0 1\npoint 0 0 {z} 2 2 2\n{material}");
        let mut got = Vec::new();
        for integrator in &MONTE_CARLO[..3] {
            let s = scene(&plane(integrator, &light));
            let m = &s.materials[s.meshes[0].triangle_material[0] as usize];
            let (n, wo, wi) = (Vec3::Z, Vec3::Z, Vec3::new(0.0, 0.0, z.signum()));
            let f = if m.is_dielectric() {
                m.dielectric_eval(n, wo, wi)
            } else {
                m.eval(n, wo, wi)
            };
            let want = (f * 2.0 / (h * h)).as_dvec3().to_array();
            assert!(want[0] > 0.0, "{material}");
            let l = radiance(&s, &ray);
            assert_close(l, want, &format!("{material} {integrator} at {z}"));
            got.push(l);
        }
        assert_eq!(got[0], got[1], "NEE on and MIS: {material}");
    }
}

/// The mean luminance of the scene's image over `runs` renders of `spp` samples with
/// different seeds, and its standard error.
fn image_mean(scene: &Scene, spp: u32, runs: u64) -> (f64, f64) {
    let means: Vec<f64> = (0..runs)
        .map(|seed| {
            let options = RenderOptions {
                threads: Some(2),
                spp: Some(spp),
                seed,
                ..RenderOptions::default()
            };
            let img = render(scene, &options, &|_, _| {}, None).unwrap().0;
            let m = img.pixels.iter().copied().sum::<Vec3>() / img.pixels.len() as f32;
            (0.2126 * m.x + 0.7152 * m.y + 0.0722 * m.z) as f64
        })
        .collect();
    let n = runs as f64;
    let mu = means.iter().sum::<f64>() / n;
    let var = means.iter().map(|m| (m - mu).powi(2)).sum::<f64>() / (n - 1.0);
    (mu, (var / n).sqrt())
}

#[test]
fn an_area_light_and_a_point_light_together_converge_to_the_sum_of_each_alone() {
    // A box on the floor under a quad light and a point light beside it, three bounces
    // under MIS, rendered through the wavefronts (whose lanes leave the scene with the
    // point light to the scalar vertex): light sampling splits its samples between the
    // two, and the image is the sum of each alone.
    let base = "size 16 12\ncamera 0 -4 3 0 0 0.5 0 0 1 40\nintegrator pathtracer\n\
                maxdepth 3\nnexteventestimation mis\nimportancesampling brdf\nambient 0 0 0\n\
                diffuse 0.6 0.6 0.6\nbox -0.5 -0.5 0 0.5 0.5 1\n\
                vertex -4 -4 0\nvertex 0 -4 0\nvertex 4 -4 0\nvertex -4 0 0\nvertex 0 0 0\n\
                vertex 4 0 0\nvertex -4 4 0\nvertex 0 4 0\nvertex 4 4 0\n\
                tri 0 1 4\ntri 0 4 3\ntri 1 2 5\ntri 1 5 4\ntri 3 4 7\ntri 3 7 6\n\
                tri 4 5 8\ntri 4 8 7\n";
    let area = "quadLight -0.5 -0.5 3 1 0 0 0 1 0 4 4 4\n";
    let point = "attenuation 0 0 1\npoint 1.5 -1 2 3 3 3\n";
    let both = scene(&format!("{base}{area}{point}"));
    // The floor's eight triangles are the batch mesh, whose Lambertian hits the lanes take
    // where they may.
    assert!(both
        .batch_triangle(&both.intersect(&onto(1.0, 1.0)).unwrap())
        .is_some());
    let split = both.light_split();
    assert!(
        split.punctual() > 0.25 && split.emitters() > 0.25,
        "{split:?}"
    );
    let (spp, runs) = (16, 8);
    let (l_area, se_area) = image_mean(&scene(&format!("{base}{area}")), spp, runs);
    let (l_point, se_point) = image_mean(&scene(&format!("{base}{point}")), spp, runs);
    let (l_both, se_both) = image_mean(&both, spp, runs);
    let se = (se_area * se_area + se_point * se_point + se_both * se_both).sqrt();
    assert!(
        (l_both - (l_area + l_point)).abs() < 4.0 * se,
        "both {l_both} +- {se_both}, area {l_area} +- {se_area}, point {l_point} +- {se_point}"
    );
    assert!(
        l_area > 10.0 * se && l_point > 10.0 * se,
        "each light shows"
    );
}
