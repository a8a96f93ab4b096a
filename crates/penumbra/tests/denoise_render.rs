//! Open Image Denoise on a real render: a 4-spp path-traced image of `scenes/glossy.test`
//! (rough and sharp glossy spheres under an area light), denoised, is far closer to a
//! 256-spp render of another seed than the raw 4-spp image is. Skips, logged, where the
//! library is absent (see `penumbra::denoise::library`).

use penumbra::denoise::library::Search;
use penumbra::denoise::{DenoiseInput, DenoiseOptions, Denoiser};
use penumbra::format::overrides::Overrides;
use penumbra::format::scene_file::load;
use penumbra::format::test_scene::ParseOptions;
use penumbra::test_support::{skip, SkipReason};
use penumbra::{render, RenderOptions};

fn rel_mse(image: &[f32], reference: &[f32]) -> f64 {
    let sum: f64 = image
        .iter()
        .zip(reference)
        .map(|(&a, &r)| ((a - r) as f64).powi(2) / ((r as f64).powi(2) + 0.01))
        .sum();
    sum / image.len() as f64
}

#[test]
fn a_denoised_low_spp_render_is_far_closer_to_the_reference() {
    let search = Search::from_env();
    if let Err(not_found) = search.find() {
        skip(SkipReason::ToolMissing, &not_found.to_string());
        return;
    }
    let denoiser = Denoiser::load_with(&search).unwrap();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/glossy.test");
    let overrides = Overrides {
        size: Some((160, 80)),
        ..Overrides::default()
    };
    let scene = load(&path, ParseOptions::default(), &overrides, |_| {})
        .unwrap()
        .scene;
    let run = |spp, seed| {
        let options = RenderOptions {
            spp: Some(spp),
            seed,
            ..RenderOptions::default()
        };
        let image = render(&scene, &options, &|_, _| {}, None).unwrap().0;
        image
            .pixels
            .iter()
            .flat_map(|p| p.to_array())
            .collect::<Vec<f32>>()
    };
    let reference = run(256, 1);
    let raw = run(4, 0);
    let input = DenoiseInput {
        width: 160,
        height: 80,
        color: &raw,
        albedo: None,
        normal: None,
    };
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
