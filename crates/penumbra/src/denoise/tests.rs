use super::*;
use crate::test_support::{skip, SkipReason};
use std::path::PathBuf;

/// The denoiser, where the library is found from the environment; otherwise `None` after a
/// skip that says where it was looked for. A library found but failing to load fails.
pub(crate) fn denoiser_or_skip() -> Option<Denoiser> {
    let search = Search::from_env();
    if let Err(not_found) = search.find() {
        skip(SkipReason::ToolMissing, &not_found.to_string());
        return None;
    }
    Some(Denoiser::load_with(&search).expect("the library was found, so it must load"))
}

/// A seeded uniform generator in [0, 1) (SplitMix64).
fn uniforms(seed: u64) -> impl FnMut() -> f32 {
    let mut state = seed;
    move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// Mean squared error relative to the truth's squared value (plus 0.01, as in relMSE).
fn rel_mse(image: &[f32], truth: &[f32]) -> f64 {
    let sum: f64 = image
        .iter()
        .zip(truth)
        .map(|(&a, &t)| {
            let d = (a - t) as f64;
            d * d / ((t as f64) * (t as f64) + 0.01)
        })
        .sum();
    sum / image.len() as f64
}

/// `truth` times a noise factor of mean 1: each value the mean of `spp` exponential draws,
/// like a Monte Carlo estimate of that many samples.
fn noisy(truth: &[f32], spp: usize, seed: u64) -> Vec<f32> {
    let mut u = uniforms(seed);
    truth
        .iter()
        .map(|&t| {
            let mean: f32 = (0..spp).map(|_| -(1.0 - u()).ln()).sum::<f32>() / spp as f32;
            t * mean
        })
        .collect()
}

/// A smooth HDR gradient of `w x h` pixels, three floats each, 0.05 to about 2.
fn gradient(w: usize, h: usize) -> Vec<f32> {
    (0..w * h)
        .flat_map(|i| {
            let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            [0.05 + 2.0 * x, 0.05 + y, 0.05 + x * y]
        })
        .collect()
}

#[test]
fn missing_library_names_every_place_looked_in() {
    let empty = std::env::temp_dir().join(format!("penumbra-oidn-none-{}", std::process::id()));
    std::fs::create_dir_all(&empty).unwrap();
    let search = Search {
        oidn_dir: Some(empty.clone()),
        pyoidn_packages: vec![PathBuf::from("/no/such/pyoidn")],
        pythons: vec![],
        system: true,
    };
    let err = Denoiser::load_with(&search).err().expect("nothing to load");
    let text = err.to_string();
    assert!(
        text.contains(&empty.display().to_string())
            && text.contains(library::OIDN_DIR_ENV)
            && text.contains("nowhere else")
            && text.contains(library::PYOIDN_REQUIREMENT),
        "{text}"
    );
    let search = Search {
        oidn_dir: None,
        pyoidn_packages: vec![PathBuf::from("/no/such/pyoidn")],
        pythons: vec![PathBuf::from("/no/such/python3")],
        system: false,
    };
    let text = search.find().unwrap_err().to_string();
    for place in [
        "PENUMBRA_OIDN_DIR (unset)",
        "/no/such/pyoidn/oidn/lib/libOpenImageDenoise.so.2",
        "pyoidn of /no/such/python3: cannot run it",
    ] {
        assert!(text.contains(place), "{place} not in: {text}");
    }
    std::fs::remove_dir_all(&empty).unwrap();
}

#[test]
fn a_library_that_is_not_oidn_is_refused() {
    // A real shared library under OIDN's name: loads, lacks the symbols.
    let libc = ["/lib/x86_64-linux-gnu/libc.so.6", "/usr/lib64/libc.so.6"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.is_file());
    let Some(libc) = libc else {
        skip(SkipReason::ToolMissing, "no libc.so.6 at a known path");
        return;
    };
    let dir = std::env::temp_dir().join(format!("penumbra-oidn-fake-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fake = dir.join(library::LIBRARY_FILE);
    let _ = std::fs::remove_file(&fake);
    std::os::unix::fs::symlink(&libc, &fake).unwrap();
    let search = Search {
        oidn_dir: Some(dir.clone()),
        ..Search::default()
    };
    let err = Denoiser::load_with(&search)
        .err()
        .expect("libc is no denoiser");
    let text = err.to_string();
    assert!(
        text.contains("no oidnNewDevice") && text.contains("not Open Image Denoise 2"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn inputs_that_do_not_fit_are_refused_before_any_work() {
    let px = vec![0.5; 12];
    let input = |w, h, albedo, normal| DenoiseInput {
        width: w,
        height: h,
        color: &px,
        albedo,
        normal,
    };
    assert!(input(2, 2, None, None).validate().is_ok());
    assert!(input(2, 2, Some(&px[..]), Some(&px[..])).validate().is_ok());
    let err = input(3, 2, None, None).validate().unwrap_err();
    assert!(
        err.contains("beauty has 12 values") && err.contains("need 18"),
        "{err}"
    );
    let err = input(2, 2, Some(&px[..9]), None).validate().unwrap_err();
    assert!(err.contains("albedo has 9"), "{err}");
    let err = input(2, 2, None, Some(&px[..])).validate().unwrap_err();
    assert!(err.contains("needs an albedo"), "{err}");
    assert!(input(0, 2, None, None)
        .validate()
        .unwrap_err()
        .contains("0x2"));
}

#[test]
fn a_noisy_smooth_image_comes_back_close_to_its_truth() {
    let Some(denoiser) = denoiser_or_skip() else {
        return;
    };
    let (w, h) = (128, 96);
    let truth = gradient(w, h);
    let noisy = noisy(&truth, 4, 29);
    let input = DenoiseInput::beauty(w, h, &noisy);
    let out = denoiser
        .denoise(&input, &DenoiseOptions::default())
        .unwrap();
    let (before, after) = (rel_mse(&noisy, &truth), rel_mse(&out, &truth));
    eprintln!("gradient: relative MSE {before:.5} noisy, {after:.5} denoised");
    assert!(
        after * 20.0 < before,
        "relative MSE {before:.5} noisy, {after:.5} denoised ({} device): want 20x lower",
        denoiser.device_type()
    );
}

/// A checkerboard albedo of 3-pixel squares (0.1 and 0.9 in every channel) under a light of
/// radiance 1, its normal facing the camera everywhere; returns (albedo, normal, truth).
fn checker(w: usize, h: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let albedo: Vec<f32> = (0..w * h)
        .flat_map(|i| {
            let on = ((i % w) / 3 + (i / w) / 3).is_multiple_of(2);
            [if on { 0.9 } else { 0.1 }; 3]
        })
        .collect();
    let normal = [0.0, 0.0, 1.0].repeat(w * h);
    let truth = albedo.clone();
    (albedo, normal, truth)
}

#[test]
fn the_albedo_keeps_texture_detail_that_the_beauty_alone_loses() {
    let Some(denoiser) = denoiser_or_skip() else {
        return;
    };
    let (w, h) = (96, 96);
    let (albedo, normal, truth) = checker(w, h);
    let noisy = noisy(&truth, 2, 7);
    let run = |albedo: Option<&[f32]>, normal: Option<&[f32]>, prefilter: bool| {
        let input = DenoiseInput {
            width: w,
            height: h,
            color: &noisy,
            albedo,
            normal,
        };
        let options = DenoiseOptions {
            prefilter,
            ..DenoiseOptions::default()
        };
        denoiser.denoise(&input, &options).unwrap()
    };
    let alone = rel_mse(&run(None, None, true), &truth);
    let with_aux = rel_mse(&run(Some(&albedo), Some(&normal), true), &truth);
    eprintln!("checker: relative MSE {alone:.5} beauty alone, {with_aux:.5} with aux");
    assert!(
        with_aux * 4.0 < alone,
        "relative MSE {alone:.5} from the beauty alone, {with_aux:.5} with albedo and normal"
    );
    // Noise-free auxiliary buffers: prefiltering them must change little, but the options
    // reach OIDN (cleanAux changes the network's weights, so the bits differ).
    let unfiltered = run(Some(&albedo), Some(&normal), false);
    let prefiltered = run(Some(&albedo), Some(&normal), true);
    assert_ne!(unfiltered, prefiltered);
}

#[test]
fn non_finite_pixels_are_denoised_as_black() {
    let Some(denoiser) = denoiser_or_skip() else {
        return;
    };
    let (w, h) = (32, 32);
    let truth = gradient(w, h);
    let mut noisy = noisy(&truth, 8, 3);
    let mut zeroed = noisy.clone();
    for (i, bad) in [
        (100, f32::NAN),
        (401, f32::INFINITY),
        (702, f32::NEG_INFINITY),
    ] {
        noisy[i] = bad;
        zeroed[i] = 0.0;
    }
    let run = |color: &[f32]| {
        let input = DenoiseInput::beauty(w, h, color);
        denoiser
            .denoise(&input, &DenoiseOptions::default())
            .unwrap()
    };
    let out = run(&noisy);
    assert!(out.iter().all(|v| v.is_finite()));
    assert_eq!(out, run(&zeroed));
}

/// A 4-spp path-traced image of `scenes/glossy.test` (rough and sharp glossy spheres under
/// an area light), denoised, is far closer to a 256-spp render of another seed than the raw
/// 4-spp image is.
#[test]
fn a_denoised_low_spp_render_is_far_closer_to_the_reference() {
    let Some(denoiser) = denoiser_or_skip() else {
        return;
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/glossy.test");
    let overrides = crate::format::overrides::Overrides {
        size: Some((160, 80)),
        ..Default::default()
    };
    let scene = crate::format::scene_file::load(&path, Default::default(), &overrides, |_| {})
        .unwrap()
        .scene;
    let run = |spp, seed| {
        let options = crate::RenderOptions {
            spp: Some(spp),
            seed,
            ..crate::RenderOptions::default()
        };
        let image = crate::render(&scene, &options, &|_, _| {}, None).unwrap().0;
        image
            .pixels
            .iter()
            .flat_map(|p| p.to_array())
            .collect::<Vec<f32>>()
    };
    let reference = run(256, 1);
    let raw = run(4, 0);
    let input = DenoiseInput::beauty(160, 80, &raw);
    let denoised = denoiser
        .denoise(&input, &DenoiseOptions::default())
        .unwrap();
    let (before, after) = (rel_mse(&raw, &reference), rel_mse(&denoised, &reference));
    eprintln!("glossy 160x80: relative MSE {before:.5} at 4 spp, {after:.5} denoised");
    assert!(
        after * 4.0 < before,
        "relative MSE {before:.5} raw, {after:.5} denoised"
    );
}
