//! The environment light through the integrators, against closed forms: the white furnace,
//! a perfect mirror, a single bright texel over a plane, and light sampling against BSDF
//! sampling under a real map.

use crate::format::test_scene::{parse, ParseOptions};
use crate::light::EnvironmentLight;
use crate::math::Vec3;
use crate::{render, Image, RenderOptions, Scene};
use std::f32::consts::PI;

/// The scene of `text` with `env` set on its builder (where the text sets none).
fn scene(text: &str, env: Option<EnvironmentLight>) -> Scene {
    let mut parsed = parse("env.test", text, ParseOptions { strict: true }).unwrap();
    if env.is_some() {
        parsed.builder.environment(env);
    }
    parsed.builder.build().unwrap()
}

fn image(scene: &Scene, spp: u32, seed: u64) -> Image {
    let options = RenderOptions {
        threads: Some(2),
        spp: Some(spp),
        seed,
        ..RenderOptions::default()
    };
    render(scene, &options, &|_, _| {}, None).unwrap().0
}

fn mean(img: &Image) -> Vec3 {
    img.pixels.iter().copied().sum::<Vec3>() / img.pixels.len() as f32
}

/// The path tracer's settings under next event estimation `nee`.
const NEE: [&str; 3] = ["off", "on", "mis"];

/// A 12 x 12 image nearly filled by a unit sphere, which the text after it (its material
/// first) adds with [`SPHERE`].
const CAMERA: &str = "size 12 12\ncamera 0 0 4 0 0 0 0 1 0 30\n";
const SPHERE: &str = "sphere 0 0 0 1\n";

#[test]
fn a_white_sphere_vanishes_in_the_white_furnace() {
    // Every ray sees radiance 1, so does every pixel: a white Lambertian surface lit by 1
    // from every direction reflects 1. Off: cosine sampling's weight is exactly 1.
    for integrator in [
        "integrator direct\nlightsamples 4\n".to_string(),
        "integrator pathtracer\nmaxdepth -1\nrussianroulette on\nrrdepth 1\n".into(),
        "integrator pathtracer\nmaxdepth 4\n".into(),
    ] {
        for nee in NEE {
            let text = format!(
                "{CAMERA}{integrator}nexteventestimation {nee}\nimportancesampling brdf\n\
                 envcolor 1 1 1\ndiffuse 1 1 1\n{SPHERE}"
            );
            let img = image(&scene(&text, None), 256, 0);
            let m = mean(&img);
            assert!(
                (m - Vec3::ONE).abs().max_element() < 0.02,
                "{integrator} {nee}: {m}"
            );
            // One sample of light sampling alone has a standard deviation of 1.3 (sqrt(5/3)):
            // 0.08 over 256; five of those.
            for p in &img.pixels {
                assert!(
                    (*p - Vec3::ONE).abs().max_element() < 0.4,
                    "{integrator} {nee}: {p}"
                );
            }
        }
    }
}

#[test]
fn a_smooth_metal_sphere_mirrors_a_constant_environment_exactly() {
    // Metallic 1 with a white base and roughness 0: a perfect mirror with Fresnel 1, so
    // every pixel, sphere or not, is the environment's colour, without noise.
    let c = Vec3::new(0.25, 0.5, 0.75);
    for integrator in [
        "integrator direct\n",
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation off\n",
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation on\n",
        "integrator pathtracer\nmaxdepth 3\nnexteventestimation mis\n",
    ] {
        let text = format!(
            "{CAMERA}{integrator}envcolor {} {} {}\nbrdf pbr\nmetallic 1\nroughness 0\n\
             diffuse 1 1 1\n{SPHERE}",
            c.x, c.y, c.z
        );
        let img = image(&scene(&text, None), 4, 0);
        for p in &img.pixels {
            assert!((*p - c).abs().max_element() < 1e-5, "{integrator}: {p}");
        }
    }
}

#[test]
fn one_bright_texel_lights_a_plane_from_its_direction() {
    // A black 64 x 33 map with one grey texel of radiance `c` at column i, row j: the
    // direction of its centre is (sin 2 pi u sin theta, cos theta, -cos 2 pi u sin theta)
    // with u = (i + 1/2) / 64, theta = pi j / 32; its bilinear hat spans one cell of
    // (u, v), that is 2 pi^2 sin(theta) / (64 * 32) steradians. A white Lambertian plane
    // facing +Y reflects cos(theta) c omega / pi.
    let (w, h, i, j, c) = (64usize, 33usize, 11usize, 10usize, 500.0f32);
    let mut rgb = vec![0.0; w * h * 3];
    rgb[(j * w + i) * 3..(j * w + i) * 3 + 3].fill(c);
    let env = EnvironmentLight::from_texels(w, h, rgb, 1.0, 0.0).unwrap();
    let (u, theta) = ((i as f32 + 0.5) / w as f32, PI * j as f32 / (h - 1) as f32);
    let dir = Vec3::new(
        (2.0 * PI * u).sin() * theta.sin(),
        theta.cos(),
        -(2.0 * PI * u).cos() * theta.sin(),
    );
    assert!((env.radiance(dir) - Vec3::splat(c)).abs().max_element() < 1e-2);
    let omega = 2.0 * PI * PI * theta.sin() / (w * (h - 1)) as f32;
    let want = theta.cos() * c * omega / PI;
    // The same texel seen from the plane's other half-space lights nothing.
    let below = EnvironmentLight::from_texels(w, h, vec![0.0; w * h * 3], 1.0, 0.0).unwrap();
    let plane = "size 8 8\ncamera 0 5 0 0 0 0 0 0 -1 20\ndiffuse 1 1 1\n\
                 vertex -100 0 -100\nvertex 100 0 -100\nvertex 100 0 100\nvertex -100 0 100\n\
                 tri 0 2 1\ntri 0 3 2\n";
    for integrator in [
        "integrator direct\nlightsamples 4\n",
        "integrator pathtracer\nmaxdepth 1\nnexteventestimation on\n",
        "integrator pathtracer\nmaxdepth 1\nnexteventestimation mis\nimportancesampling brdf\n",
    ] {
        let text = format!("{plane}{integrator}");
        let m = mean(&image(&scene(&text, Some(env.clone())), 1024, 0));
        // The hat's curvature of cos x sin over +-1/32 of pi: under 0.5 %; the noise of
        // 65536 samples (one sample's relative deviation: at most 0.9, the radiance being
        // bilinear in a cell where the density is constant), under 0.4 %.
        assert!(
            (m - Vec3::splat(want)).abs().max_element() < 0.015 * want,
            "{integrator}: {m}, want {want}"
        );
        let dark = mean(&image(&scene(&text, Some(below.clone())), 4, 0));
        assert_eq!(dark, Vec3::ZERO, "{integrator}");
    }
}

#[test]
fn light_and_bsdf_sampling_agree_under_a_real_map() {
    let Some(map) = crate::test_support::shared_path(
        env!("CARGO_MANIFEST_DIR"),
        "envmaps/venice_sunset_1k.hdr",
    ) else {
        return;
    };
    let env = EnvironmentLight::load(&map, 1.0, 0.0).unwrap();
    // A grey sphere on a finite floor under a quad light, two bounces: shadowed,
    // inter-reflected light, the environment and the emitter sharing light sampling.
    let base = "size 10 10\ncamera 0 2 5 0 0.5 0 0 1 0 35\nintegrator pathtracer\nmaxdepth 2\n\
                importancesampling brdf\nenvvisible off\ndiffuse 0.6 0.6 0.6\n\
                sphere 0 1 0 1\ndiffuse 0.5 0.4 0.3\n\
                vertex -3 0 -3\nvertex 3 0 -3\nvertex 3 0 3\nvertex -3 0 3\n\
                tri 0 2 1\ntri 0 3 2\nquadLight -1 3 -1 0 0 2 2 0 0 2 2 2\n";
    assert!((0.05..0.95).contains(&scene(base, Some(env.clone())).environment_probability()));
    // Image means (luminance) of independent renders, their mean and standard error.
    let estimate = |nee: &str, spp: u32| {
        let s = scene(
            &format!("{base}nexteventestimation {nee}\n"),
            Some(env.clone()),
        );
        let runs: Vec<f64> = (0..6)
            .map(|seed| {
                let m = mean(&image(&s, spp, seed));
                (0.2126 * m.x + 0.7152 * m.y + 0.0722 * m.z) as f64
            })
            .collect();
        let n = runs.len() as f64;
        let mu = runs.iter().sum::<f64>() / n;
        let var = runs.iter().map(|r| (r - mu).powi(2)).sum::<f64>() / (n - 1.0);
        (mu, (var / n).sqrt())
    };
    let (off, off_se) = estimate("off", 256);
    for nee in ["on", "mis"] {
        let (l, se) = estimate(nee, 32);
        // Five standard errors of the difference, and 0.5 % for the errors' own noise.
        let tol = 5.0 * (off_se * off_se + se * se).sqrt() + 0.005 * off;
        assert!(
            (l - off).abs() < tol,
            "{nee}: {l} +- {se} against BSDF sampling {off} +- {off_se}"
        );
        assert!(l > 0.0);
    }
}

#[test]
fn the_environment_is_chosen_by_its_share_of_the_power_with_a_floor() {
    // A 2 x 1 quad light of radiance 3 (power: luminance x area = 6) and a constant
    // environment of 0.5 around the light's bounds, a sphere of radius sqrt(5)/2: power
    // r^2 x 4 pi x 0.5.
    let text = "size 4 4\ncamera 0 0 4 0 0 0 0 1 0 30\nintegrator pathtracer\n\
                quadLight 0 0 0 2 0 0 0 1 0 3 3 3\nenvcolor 0.5 0.5 0.5\n";
    let s = scene(text, None);
    let env_power = 1.25 * 4.0 * PI * 0.5;
    let share = env_power / (env_power + 6.0);
    // A quarter kept for each side, the rest by the share.
    let want = 0.25 + 0.5 * share;
    assert!((s.environment_probability() - want).abs() < 1e-5);
    let no_env = scene(&text.replace("envcolor 0.5 0.5 0.5\n", ""), None);
    assert_eq!(no_env.environment_probability(), 0.0);
    let only_env = scene(
        &text.replace("quadLight 0 0 0 2 0 0 0 1 0 3 3 3\n", "sphere 0 0 0 1\n"),
        None,
    );
    assert_eq!(only_env.environment_probability(), 1.0);
}

#[test]
fn analytic_direct_shows_the_environment_as_background_only() {
    let text =
        format!("{CAMERA}integrator analyticdirect\nenvcolor 0.5 0.5 0.5\ndiffuse 1 1 1\n{SPHERE}");
    let img = image(&scene(&text, None), 1, 0);
    // The corners see the environment, the centre the unlit sphere.
    assert_eq!(img.pixels[0], Vec3::splat(0.5));
    assert_eq!(img.pixels[6 * 12 + 6], Vec3::ZERO);
}

#[test]
fn direct_light_through_rough_glass_from_inside_matches_the_path_tracer() {
    // The camera at the centre of a rough glass sphere under a constant sky: the sphere's
    // inside reflects nothing it can see lit, so the direct integrator's estimate (light
    // and scattering samples, MIS) is the light transmitted inward, which the path tracer
    // at depth 1 without light sampling finds by scattering alone.
    let base = "size 8 8\ncamera 0 0 0 0 0 -1 0 1 0 60\nenvcolor 1 1 1\nbrdf ggx\n\
                roughness 0.8\ntransmission 1 1 1\nior 1.5\nsphere 0 0 0 1\n";
    let lum = |m: Vec3| (0.2126 * m.x + 0.7152 * m.y + 0.0722 * m.z) as f64;
    let estimate = |integrator: &str, spp: u32| {
        let s = scene(&format!("{base}{integrator}"), None);
        let runs: Vec<f64> = (0..4)
            .map(|seed| lum(mean(&image(&s, spp, seed))))
            .collect();
        let mu = runs.iter().sum::<f64>() / 4.0;
        let var = runs.iter().map(|r| (r - mu).powi(2)).sum::<f64>() / 3.0;
        (mu, (var / 4.0).sqrt())
    };
    let (path, path_se) = estimate(
        "integrator pathtracer\nmaxdepth 1\nnexteventestimation off\n",
        256,
    );
    let (direct, direct_se) = estimate("integrator direct\nlightsamples 4\n", 64);
    assert!(path > 0.1, "light comes through: {path}");
    let tol = 5.0 * (path_se * path_se + direct_se * direct_se).sqrt() + 0.005 * path;
    assert!(
        (direct - path).abs() < tol,
        "direct {direct} +- {direct_se} against the path tracer {path} +- {path_se}"
    );
}
