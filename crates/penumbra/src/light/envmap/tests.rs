//! Tests of the environment light against the documented orientation (evaluated in f64
//! here, independently of the light's own mapping), quadrature over the sphere and brute
//! force (uniform sampling); reading image files in `files.rs`.

mod files;

use super::*;
use crate::sampling::Pcg32;
use std::f64::consts::PI as PI64;

fn next_u(rng: &mut Pcg32) -> Vec2 {
    Vec2::new(rng.next_f32(), rng.next_f32())
}

/// The map direction of image point (u, v), by the formula in the module documentation.
fn documented_direction(u: f64, v: f64) -> Vec3 {
    let (st, ct) = (PI64 * v).sin_cos();
    let (sp, cp) = (2.0 * PI64 * u).sin_cos();
    Vec3::new((sp * st) as f32, ct as f32, (-cp * st) as f32)
}

/// The direction of the centre of texel (column `i`, row `j`) of a `w x h` map.
fn texel_direction(i: usize, j: usize, w: usize, h: usize) -> Vec3 {
    documented_direction((i as f64 + 0.5) / w as f64, j as f64 / (h - 1) as f64)
}

/// The image point of unit map direction `d`, inverting the documented formula in f64.
fn documented_uv(d: Vec3) -> (f64, f64) {
    let d = d.as_dvec3().normalize();
    let u = d.x.atan2(-d.z) / (2.0 * PI64);
    (u.rem_euclid(1.0), d.y.clamp(-1.0, 1.0).acos() / PI64)
}

/// Random RGB texels in [0, 4), some texels ten times brighter.
fn random_texels(w: usize, h: usize, seed: u64) -> Vec<f32> {
    let mut rng = Pcg32::new(seed, 3);
    (0..3 * w * h)
        .map(|_| {
            let x = 4.0 * rng.next_f32();
            if rng.next_f32() < 0.05 {
                10.0 * x
            } else {
                x
            }
        })
        .collect()
}

fn texel(rgb: &[f32], w: usize, i: usize, j: usize) -> Vec3 {
    let k = 3 * (j * w + i);
    Vec3::new(rgb[k], rgb[k + 1], rgb[k + 2])
}

fn assert_close(a: Vec3, b: Vec3, rel: f32, what: &str) {
    let tol = rel * b.abs().max_element().max(1e-3);
    assert!((a - b).abs().max_element() <= tol, "{what}: {a} vs {b}");
}

/// The integral over the sphere of `f` by the midpoint rule on an `nu x nv` grid of (u, v).
fn sphere_quadrature(nu: usize, nv: usize, f: impl Fn(Vec3) -> glam::DVec3) -> glam::DVec3 {
    let mut sum = glam::DVec3::ZERO;
    for b in 0..nv {
        let v = (b as f64 + 0.5) / nv as f64;
        let weight = 2.0 * PI64 * PI64 * (PI64 * v).sin() / (nu * nv) as f64;
        for a in 0..nu {
            let u = (a as f64 + 0.5) / nu as f64;
            sum += f(documented_direction(u, v)) * weight;
        }
    }
    sum
}

/// A light from `rgb` texels, `w x h`.
fn light(w: usize, h: usize, rgb: &[f32], scale: f32, rotation: f32) -> EnvironmentLight {
    EnvironmentLight::from_texels(w, h, rgb.to_vec(), scale, rotation).unwrap()
}

#[test]
fn every_texel_centre_lies_in_the_documented_direction() {
    let (w, h) = (8, 5);
    let rgb = random_texels(w, h, 2);
    let env = light(w, h, &rgb, 1.0, 0.0);
    for j in 0..h {
        for i in 0..w {
            // The poles themselves are singular (every column meets there): just off them.
            let v = (j as f64 / (h - 1) as f64).clamp(1e-6, 1.0 - 1e-6);
            let d = documented_direction((i as f64 + 0.5) / w as f64, v);
            assert_close(env.radiance(d), texel(&rgb, w, i, j), 1e-4, "texel");
            // Any length.
            assert_close(env.radiance(d * 7.5), texel(&rgb, w, i, j), 1e-4, "scaled");
        }
    }
}

#[test]
fn u_runs_from_minus_z_through_plus_x_and_the_centre_faces_plus_z() {
    // Four columns, centred at u = 1/8, 3/8, 5/8, 7/8; row 1 of 3 on the horizon.
    let cols = [Vec3::X, Vec3::Y, Vec3::Z, Vec3::splat(1.0)];
    let mut rgb = Vec::new();
    for _ in 0..3 {
        for c in cols {
            rgb.extend_from_slice(&c.to_array());
        }
    }
    let env = light(4, 3, &rgb, 1.0, 0.0);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    // Column 0 at 45 degrees between -Z and +X, column 1 between +X and +Z, and so on.
    assert_close(env.radiance(Vec3::new(s, 0.0, -s)), cols[0], 1e-5, "col 0");
    assert_close(env.radiance(Vec3::new(s, 0.0, s)), cols[1], 1e-5, "col 1");
    assert_close(env.radiance(Vec3::new(-s, 0.0, s)), cols[2], 1e-5, "col 2");
    assert_close(env.radiance(Vec3::new(-s, 0.0, -s)), cols[3], 1e-5, "col 3");
    // The axes, halfway between column centres: +Z is the image's centre.
    let mid = |a: usize, b: usize| (cols[a] + cols[b]) * 0.5;
    assert_close(env.radiance(Vec3::X), mid(0, 1), 1e-5, "+X, u = 1/4");
    assert_close(env.radiance(Vec3::Z), mid(1, 2), 1e-5, "+Z, u = 1/2");
    assert_close(env.radiance(-Vec3::X), mid(2, 3), 1e-5, "-X, u = 3/4");
    assert_close(env.radiance(-Vec3::Z), mid(3, 0), 1e-5, "-Z, the seam");
}

#[test]
fn the_top_row_is_up_and_radiance_is_bilinear_between_texel_centres() {
    let (w, h) = (6, 4);
    let rgb = random_texels(w, h, 3);
    let env = light(w, h, &rgb, 1.0, 0.0);
    let t = |i: usize, j: usize| texel(&rgb, w, i, j);
    // Just below +Y: the top row; just above -Y: the bottom row.
    let (u0, u5) = (0.5 / 6.0, 5.5 / 6.0);
    assert_close(
        env.radiance(documented_direction(u0, 1e-6)),
        t(0, 0),
        1e-4,
        "top",
    );
    assert_close(
        env.radiance(documented_direction(u5, 1.0 - 1e-6)),
        t(5, 3),
        1e-4,
        "bottom",
    );
    // A quarter of the way from column 2 to 3 and a third of the way from row 1 to 2.
    let (u, v) = ((2.25 + 0.5) / 6.0, (1.0 + 1.0 / 3.0) / 3.0);
    let top = t(2, 1) * 0.75 + t(3, 1) * 0.25;
    let bottom = t(2, 2) * 0.75 + t(3, 2) * 0.25;
    let expected = top * (2.0 / 3.0) + bottom / 3.0;
    assert_close(
        env.radiance(documented_direction(u, v)),
        expected,
        1e-4,
        "bilinear",
    );
    // Across the seam: halfway between the last column and the first.
    let seam = (t(5, 2) + t(0, 2)) * 0.5;
    assert_close(
        env.radiance(documented_direction(0.0, 2.0 / 3.0)),
        seam,
        1e-4,
        "seam",
    );
}

#[test]
fn rotation_turns_the_map_about_plus_y_in_the_stated_sense() {
    let (w, h) = (10, 7);
    let rgb = random_texels(w, h, 4);
    let plain = light(w, h, &rgb, 1.0, 0.0);
    let mut rng = Pcg32::new(4, 4);
    for degrees in [90.0f32, -30.0, 217.5] {
        let turned = light(w, h, &rgb, 1.0, degrees);
        let (s, c) = (degrees as f64).to_radians().sin_cos();
        for _ in 0..100 {
            let d = uniform_cone(next_u(&mut rng), -1.0).as_dvec3();
            // R d, R = [[c, 0, s], [0, 1, 0], [-s, 0, c]].
            let r = glam::DVec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z).as_vec3();
            let what = format!("{degrees} degrees, {d}");
            assert_close(turned.radiance(r), plain.radiance(d.as_vec3()), 2e-4, &what);
            assert!(
                (turned.pdf(r) - plain.pdf(d.as_vec3())).abs() <= 2e-3 * plain.pdf(d.as_vec3())
            );
        }
    }
}

/// A `65 x 33` map, dark but for the texel at the image centre (column 32, row 16), which
/// lies at `u = v = 1/2`.
fn one_bright_texel() -> (usize, usize, Vec<f32>) {
    let (w, h) = (65, 33);
    let mut rgb = vec![0.0; 3 * w * h];
    let k = 3 * (16 * w + 32);
    rgb[k..k + 3].copy_from_slice(&[100.0, 50.0, 25.0]);
    (w, h, rgb)
}

#[test]
fn importance_samples_of_one_bright_texel_land_in_its_footprint() {
    let (w, h, rgb) = one_bright_texel();
    let bright = Vec3::new(100.0, 50.0, 25.0);
    for (degrees, centre) in [(0.0, Vec3::Z), (90.0, Vec3::X), (180.0, -Vec3::Z)] {
        let env = light(w, h, &rgb, 1.0, degrees);
        // The image's centre faces +Z, and a rotation of 90 degrees brings it to +X.
        assert_close(env.radiance(centre), bright, 1e-4, "the centre texel");
        let mut rng = Pcg32::new(5, degrees as u64);
        let mut mean = Vec3::ZERO;
        for _ in 0..20_000 {
            let s = env
                .sample(next_u(&mut rng))
                .expect("a sample off the poles");
            // The bilinear footprint of the texel: within one texel of its centre.
            let r = (-degrees as f64).to_radians().sin_cos();
            let d = s.wi.as_dvec3();
            let map = glam::DVec3::new(r.1 * d.x + r.0 * d.z, d.y, -r.0 * d.x + r.1 * d.z);
            let (u, v) = documented_uv(map.as_vec3());
            assert!((u - 0.5).abs() < 1.0 / w as f64, "{degrees}: u {u}");
            assert!((v - 0.5).abs() < 1.0 / (h - 1) as f64, "{degrees}: v {v}");
            assert!(s.radiance.x > 0.0);
            mean += s.wi;
        }
        let mean = mean.normalize();
        assert!(mean.dot(centre) > 0.999, "{degrees}: mean direction {mean}");
    }
}

#[test]
fn a_sample_carries_the_density_and_radiance_of_its_direction() {
    let (w, h) = (20, 11);
    let rgb = random_texels(w, h, 6);
    let env = light(w, h, &rgb, 1.5, 37.0);
    let mut rng = Pcg32::new(6, 6);
    for _ in 0..20_000 {
        let s = env
            .sample(next_u(&mut rng))
            .expect("a sample off the poles");
        assert!((s.wi.length() - 1.0).abs() < 1e-5);
        let pdf = env.pdf(s.wi);
        assert!(
            s.pdf > 0.0 && (s.pdf - pdf).abs() <= 1e-3 * pdf,
            "{} {pdf}",
            s.pdf
        );
        assert_close(s.radiance, env.radiance(s.wi), 1e-3, "radiance");
    }
}

#[test]
fn the_density_integrates_to_one_over_the_sphere() {
    let (w, h) = (24, 13);
    let rgb = random_texels(w, h, 7);
    for env in [
        light(w, h, &rgb, 1.0, 0.0),
        light(w, h, &rgb, 3.0, 111.0),
        EnvironmentLight::constant(Vec3::new(1.0, 2.0, 3.0)),
    ] {
        // Midpoints of a grid uniform in cos(theta) and phi: equal solid angles.
        let (nz, nphi) = (1024, 2048);
        let mut sum = 0.0f64;
        for a in 0..nz {
            let z = 1.0 - 2.0 * (a as f64 + 0.5) / nz as f64;
            let r = (1.0 - z * z).sqrt();
            for b in 0..nphi {
                let phi = 2.0 * PI64 * (b as f64 + 0.5) / nphi as f64;
                let d = glam::DVec3::new(r * phi.cos(), z, r * phi.sin()).as_vec3();
                sum += env.pdf(d) as f64;
            }
        }
        let integral = sum * 4.0 * PI64 / (nz * nphi) as f64;
        assert!((integral - 1.0).abs() < 2e-3, "{env:?}: {integral}");
    }
}

/// Irradiance on a plane of unit normal `n`, estimated from `n` samples: (mean, standard
/// error), in luminance.
fn irradiance_estimate(
    n: usize,
    normal: Vec3,
    mut sample: impl FnMut(Vec2) -> Option<EnvSample>,
    seed: u64,
) -> (f64, f64) {
    let mut rng = Pcg32::new(seed, 9);
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let x = match sample(next_u(&mut rng)) {
            Some(s) => {
                luminance(s.radiance) as f64 * s.wi.dot(normal).max(0.0) as f64 / s.pdf as f64
            }
            None => 0.0,
        };
        sum += x;
        sum2 += x * x;
    }
    let mean = sum / n as f64;
    let variance = (sum2 / n as f64 - mean * mean).max(0.0) * n as f64 / (n - 1) as f64;
    (mean, (variance / n as f64).sqrt())
}

#[test]
fn importance_and_uniform_sampling_agree_with_quadrature_on_the_irradiance() {
    let (w, h) = (16, 9);
    let rgb = random_texels(w, h, 8);
    let env = light(w, h, &rgb, 0.5, 20.0);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    for normal in [Vec3::Y, -Vec3::Y, Vec3::X, Vec3::new(0.0, s, -s)] {
        let quad = sphere_quadrature(w * 32, (h - 1) * 32, |d| {
            let l = luminance(env.radiance(d)) as f64;
            glam::DVec3::splat(l * d.dot(normal).max(0.0) as f64)
        })
        .x;
        let n = 200_000;
        let (is, is_se) = irradiance_estimate(n, normal, |u| env.sample(u), 1);
        let (uni, uni_se) = irradiance_estimate(n, normal, |u| Some(env.sample_uniform(u)), 2);
        let both = (is_se * is_se + uni_se * uni_se).sqrt();
        assert!(
            (is - uni).abs() < 4.0 * both,
            "{normal}: {is} +- {is_se} vs {uni} +- {uni_se}"
        );
        // The quadrature's own error is far below 1e-3 of the value.
        assert!(
            (is - quad).abs() < 4.0 * is_se + 1e-3 * quad,
            "{normal}: {is} vs {quad}"
        );
        assert!(
            (uni - quad).abs() < 4.0 * uni_se + 1e-3 * quad,
            "{normal}: {uni} vs {quad}"
        );
    }
}

#[test]
fn power_is_r_squared_times_the_luminance_over_the_sphere() {
    let (w, h) = (12, 7);
    let rgb = random_texels(w, h, 10);
    let env = light(w, h, &rgb, 2.0, 45.0);
    let quad = sphere_quadrature(w * 32, (h - 1) * 32, |d| {
        glam::DVec3::splat(luminance(env.radiance(d)) as f64)
    })
    .x;
    assert!((env.luminance_integral() as f64 - quad).abs() < 1e-4 * quad);
    assert!((env.power(3.0) as f64 - 9.0 * quad).abs() < 1e-4 * 9.0 * quad);
    // An image of one colour has the power of that constant light: 4 pi r^2 Y(L).
    let c = Vec3::new(0.5, 1.0, 2.0);
    let flat: Vec<f32> = (0..w * h).flat_map(|_| c.to_array()).collect();
    let closed_form = 4.0 * PI * 4.0 * luminance(c);
    for e in [light(w, h, &flat, 1.0, 0.0), EnvironmentLight::constant(c)] {
        assert!(
            (e.power(2.0) - closed_form).abs() < 1e-5 * closed_form,
            "{e:?}"
        );
    }
}

#[test]
fn a_constant_light_is_its_colour_everywhere_and_uniform() {
    let c = Vec3::new(0.25, 0.5, 4.0);
    let env = EnvironmentLight::constant(c);
    assert!(env.is_constant());
    assert_eq!(env.memory_bytes(), 0);
    let mut rng = Pcg32::new(11, 1);
    for _ in 0..1000 {
        let s = env.sample(next_u(&mut rng)).unwrap();
        assert_eq!(s.radiance, c);
        assert_eq!(env.radiance(s.wi * 3.0), c);
        assert_eq!(
            (s.pdf, env.pdf(s.wi)),
            (UNIFORM_SPHERE_PDF, UNIFORM_SPHERE_PDF)
        );
        assert!((s.wi.length() - 1.0).abs() < 1e-5);
    }
    assert!(format!("{env:?}").contains("constant"));
}

#[test]
fn tiny_images_are_padded_as_mitsuba_pads_them() {
    // One texel: the same radiance everywhere.
    let one = light(1, 1, &[1.0, 2.0, 3.0], 1.0, 0.0);
    let mut rng = Pcg32::new(12, 1);
    for _ in 0..100 {
        let d = uniform_cone(next_u(&mut rng), -1.0);
        assert_close(one.radiance(d), Vec3::new(1.0, 2.0, 3.0), 1e-5, "one texel");
    }
    // Two rows become three (the last repeated): rows at v = 0, 1/2 and 1.
    let two = light(1, 2, &[1.0, 1.0, 1.0, 3.0, 3.0, 3.0], 1.0, 0.0);
    assert_close(
        two.radiance(Vec3::new(0.0, 0.5, 0.866)),
        Vec3::splat(7.0 / 3.0),
        1e-3,
        "v 1/3",
    );
    assert_close(two.radiance(-Vec3::Z), Vec3::splat(3.0), 1e-5, "horizon");
    assert_close(
        two.radiance(Vec3::new(0.0, -0.9, 0.1)),
        Vec3::splat(3.0),
        1e-5,
        "below",
    );
}

#[test]
fn bad_texels_are_refused_and_negative_ones_count_as_zero() {
    let err = |w, h, rgb: Vec<f32>, scale, rot| {
        EnvironmentLight::from_texels(w, h, rgb, scale, rot)
            .unwrap_err()
            .to_string()
    };
    assert!(err(0, 4, vec![], 1.0, 0.0).contains("no texels"));
    assert!(err(40_000, 1, vec![0.0; 120_000], 1.0, 0.0).contains("too large"));
    assert!(err(2, 2, vec![0.0; 11], 1.0, 0.0).contains("11 values"));
    let mut nan = vec![1.0; 12];
    nan[7] = f32::NAN;
    assert!(err(2, 2, nan, 1.0, 0.0).contains("texel (0, 1)"));
    let mut inf = vec![1.0; 12];
    inf[3] = f32::INFINITY;
    assert!(err(2, 2, inf, 1.0, 0.0).contains("infinite"));
    assert!(err(2, 2, vec![1.0; 12], -1.0, 0.0).contains("scale"));
    assert!(err(2, 2, vec![1.0; 12], 1.0, f32::NAN).contains("rotation"));
    let negative = light(1, 1, &[-1.0, 2.0, -3.0], 1.0, 0.0);
    assert_eq!(negative.radiance(Vec3::X), Vec3::new(0.0, 2.0, 0.0));
}

#[test]
fn debug_and_memory_report_the_image() {
    let (w, h) = (8, 4);
    let env = light(w, h, &random_texels(w, h, 13), 1.0, 10.0);
    assert!(!env.is_constant());
    // Texels, cell values and cumulative distributions at least.
    assert!(env.memory_bytes() >= w * h * 12 + w * (h - 1) * 8);
    let text = format!("{env:?}");
    assert!(
        text.contains("width: 8") && text.contains("rotation_degrees: 10.0"),
        "{text}"
    );
}

/// For the irradiance on a plane of normal `normal`: (irradiance, variance of one importance
/// sample, variance of one uniform sample), exactly up to quadrature on a `2048 x 1024` grid
/// (eight points a texel of a 1k map, so that a one-texel sun is resolved).
fn exact_variances(env: &EnvironmentLight, normal: Vec3) -> (f64, f64, f64) {
    let moments = sphere_quadrature(2048, 1024, |d| {
        let f = luminance(env.radiance(d)) as f64 * d.dot(normal).max(0.0) as f64;
        let pdf = env.pdf(d) as f64;
        let second = if f > 0.0 { f * f / pdf } else { 0.0 };
        glam::DVec3::new(f, second, f * f * 4.0 * PI64)
    });
    let e = moments.x;
    (e, moments.y - e * e, moments.z - e * e)
}

/// The unit map direction of the brightest texel of an image file, by the documented
/// mapping.
fn brightest_direction(path: &std::path::Path) -> Vec3 {
    let (w, h, rgb) = load::read_image(path).unwrap();
    let lum = |k: usize| luminance(texel(&rgb, w, k % w, k / w));
    let k = (0..w * h)
        .max_by(|&a, &b| lum(a).total_cmp(&lum(b)))
        .unwrap();
    texel_direction(k % w, k / w, w, h)
}

#[test]
fn importance_sampling_beats_uniform_sampling_on_a_sunset() {
    let Some(path) = crate::test_support::shared_path(
        env!("CARGO_MANIFEST_DIR"),
        "envmaps/venice_sunset_1k.hdr",
    ) else {
        return;
    };
    let env = EnvironmentLight::load(&path, 1.0, 0.0).unwrap();
    // The sun: one texel 3 degrees above the horizon, 500 times the sky around it.
    let sun = brightest_direction(&path);
    assert!(sun.y > 0.0 && sun.y < 0.1, "{sun}");
    let toward_sun = Vec3::new(sun.x, 0.0, sun.z).normalize();
    let n = 1 << 16;
    for (normal, least_gain) in [
        (sun, 10.0),
        (toward_sun, 10.0),
        ((sun + Vec3::Y).normalize(), 10.0),
        // Facing up, the sun arrives at cos 0.06 and the sky dominates: light sampling
        // cannot know the plane's cosine, which caps the gain near 4.
        (Vec3::Y, 3.0),
    ] {
        let (e, var_is, var_uniform) = exact_variances(&env, normal);
        let gain = var_uniform / var_is;
        assert!(
            gain >= least_gain,
            "{normal}: variance {var_is} vs uniform {var_uniform}"
        );
        // At equal sample count, the importance estimate has the predicted variance and
        // mean. (Uniform sampling hits the sun about once in 300 000 samples, so its sample
        // variance says little at any affordable count; the quadrature gives it exactly.)
        let (is, is_se) = irradiance_estimate(n, normal, |u| env.sample(u), 3);
        let predicted_se = (var_is / n as f64).sqrt();
        assert!((is - e).abs() < 4.0 * predicted_se, "{normal}: {is} vs {e}");
        assert!(
            (is_se / predicted_se - 1.0).abs() < 0.1,
            "{normal}: {is_se} vs {predicted_se}"
        );
    }
}

#[test]
fn importance_sampling_beats_uniform_sampling_under_a_high_sun() {
    let Some(path) = crate::test_support::shared_path(
        env!("CARGO_MANIFEST_DIR"),
        "envmaps/royal_esplanade_1k.hdr",
    ) else {
        return;
    };
    let env = EnvironmentLight::load(&path, 1.0, 0.0).unwrap();
    // Measured at equal sample count: the sun here is broad enough for uniform sampling to
    // find it.
    let n = 1 << 14;
    for normal in [Vec3::Y, -Vec3::X] {
        let (is, is_se) = irradiance_estimate(n, normal, |u| env.sample(u), 5);
        let (uni, uni_se) = irradiance_estimate(n, normal, |u| Some(env.sample_uniform(u)), 6);
        assert!(
            (uni_se / is_se).powi(2) >= 10.0,
            "{normal}: {is} +- {is_se} vs {uni} +- {uni_se}"
        );
        assert!((is - uni).abs() < 4.0 * (is_se * is_se + uni_se * uni_se).sqrt());
    }
    let (_, var_is, var_uniform) = exact_variances(&env, Vec3::Y);
    assert!(var_uniform >= 100.0 * var_is, "{var_is} vs {var_uniform}");
}
