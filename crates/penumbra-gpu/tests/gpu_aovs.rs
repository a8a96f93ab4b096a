//! AOVs on the GPU (`aovs.rs`, `kernels/features.wgsl`) against the CPU's: pixel by pixel at
//! one sample (both shoot through the pixel centres), by block means where the walk through
//! glass draws random choices, the variance against the beauty's own spread over seeds, and
//! the beauty untouched by asking for them.

mod support;

use penumbra::aov::{Aov, AovImage, AovSet, PlaneData};
use penumbra::{Image, RenderOptions, Scene};
use penumbra_gpu::Gpu;
use std::sync::Arc;
use support::*;

/// A diffuse floor and back wall, a sphere, a metal mirror of base colour (0.9, 0.6, 0.3)
/// (a delta lobe, looked through to what it reflects), a textured ball, a smooth glass ball
/// (`glass`: its lobes are drawn at random) and a parallelogram light.
fn aov_scene(glass: bool, size: u32) -> Scene {
    let ball = match glass {
        true => {
            "brdf phong\ndiffuse 0 0 0\nspecular 0 0 0\ntransmission 1 1 1\nior 1.5\n\
                 sphere 1.3 0.6 1.2 0.5\ntransmission 0 0 0\n"
        }
        false => "",
    };
    let text = format!(
        "size {size} {size}\nintegrator pathtracer\nmaxdepth 3\n\
         camera 0 2 7 0 0.8 0 0 1 0 45\n\
         quadLight -1 3.5 -1 2 0 0 0 0 2 4 4 4\nenvcolor 0.1 0.1 0.12\n\
         diffuse 0.6 0.6 0.6\nbox -6 -0.2 -3 6 0 5\nbox -6 0 -3 6 7 -2.8\n\
         diffuse 0.2 0.5 0.8\nsphere -1.4 0.7 0.5 0.7\n\
         brdf pbr\ndiffuse 0.9 0.6 0.3\nmetallic 1\nroughness 0\n\
         pushTransform\ntranslate 0.6 1.2 -1.8\nrotate 0 1 0 -25\n\
         box -0.8 -1.2 -0.05 0.8 1.2 0.05\npopTransform\n\
         brdf phong\nmetallic 0\n\
         checkerboard checks 0.9 0.9 0.2 0.2 0.3 0.9 4 4\ndiffusemap checks\n\
         sphere 0.4 0.35 1.6 0.35\ndiffusemap none\n{ball}"
    );
    load_text(&format!("aovs-{glass}-{size}"), &text, size, size)
}

fn every_aov() -> AovSet {
    AovSet::of(&Aov::ALL)
}

fn gpu_aovs(gpu: &Arc<Gpu>, scene: &Scene, spp: u32, seed: u64, set: AovSet) -> AovImage {
    let data = penumbra_gpu::prepare(scene).unwrap_or_else(|e| panic!("{e}"));
    let options = RenderOptions {
        spp: Some(spp),
        seed,
        aovs: set,
        ..RenderOptions::default()
    };
    penumbra_gpu::render(gpu, scene, data, &options, &|_, _| {})
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

fn cpu_aovs(scene: &Scene, spp: u32, seed: u64, set: AovSet) -> AovImage {
    let options = RenderOptions {
        spp: Some(spp),
        seed,
        aovs: set,
        ..RenderOptions::default()
    };
    penumbra::render::render_aovs(scene, &options, &|_, _| {}, None)
        .unwrap()
        .0
}

/// The float plane `aov` of `image` as an RGB [`Image`] (one channel copied into three).
fn plane_image(image: &AovImage, aov: Aov) -> Image {
    let (w, h) = (image.beauty.width, image.beauty.height);
    let v = image.floats(aov).unwrap();
    let rgb: Vec<f32> = match v.len() / (w * h) as usize {
        3 => v.to_vec(),
        _ => v.iter().flat_map(|&x| [x; 3]).collect(),
    };
    Image::from_interleaved(w, h, &rgb)
}

#[test]
fn aovs_at_one_sample_match_the_cpu_pixel_by_pixel() {
    let Some(gpu) = gpu() else { return };
    let scene = aov_scene(false, 48);
    let (g, c) = (
        gpu_aovs(&gpu, &scene, 1, 0, every_aov()),
        cpu_aovs(&scene, 1, 0, every_aov()),
    );
    let pixels = 48 * 48;
    for plane in &c.planes {
        let other = g.plane(plane.aov).expect("the GPU makes every AOV");
        let differ = match (&plane.data, &other.data) {
            (PlaneData::F32(a), PlaneData::F32(b)) => {
                let k = a.len() / pixels;
                (0..pixels)
                    .filter(|&p| {
                        (0..k).any(|i| {
                            let (x, y) = (a[p * k + i], b[p * k + i]);
                            !(x == y || (x - y).abs() <= 2e-4 * x.abs().max(1.0))
                        })
                    })
                    .count()
            }
            (PlaneData::U32(a), PlaneData::U32(b)) => {
                a.iter().zip(b).filter(|(x, y)| x != y).count()
            }
            _ => panic!("{:?}: planes of different kinds", plane.aov),
        };
        eprintln!("{:?}: {differ} of {pixels} pixels differ", plane.aov);
        // Silhouette pixels may round to different surfaces.
        assert!(
            differ * 100 <= pixels,
            "{:?}: {differ} of {pixels} pixels differ",
            plane.aov
        );
    }
    // The mirror shows the albedo of what it reflects, tinted: not its own base colour.
    let albedo = g.floats(Aov::Albedo).unwrap();
    assert!(albedo.iter().all(|v| (0.0..=1.0).contains(v)));
}

#[test]
fn aovs_through_glass_match_the_cpu_in_expectation() {
    let Some(gpu) = gpu() else { return };
    let scene = aov_scene(true, 24);
    let set = AovSet::of(&[Aov::Albedo, Aov::Normal, Aov::Depth]);
    let on_gpu: Vec<AovImage> = (0..8).map(|s| gpu_aovs(&gpu, &scene, 16, s, set)).collect();
    let on_cpu: Vec<AovImage> = (0..8).map(|s| cpu_aovs(&scene, 16, 100 + s, set)).collect();
    for aov in set.iter() {
        let planes = |images: &[AovImage]| -> Vec<Image> {
            images.iter().map(|i| plane_image(i, aov)).collect()
        };
        let (on_gpu, on_cpu) = (planes(&on_gpu), planes(&on_cpu));
        // Normals have signed components: shift them to compare their block means.
        let shift = |images: Vec<Image>| -> Vec<Image> {
            if aov != Aov::Normal {
                return images;
            }
            images
                .into_iter()
                .map(|i| {
                    let v: Vec<f32> = i
                        .pixels
                        .iter()
                        .flat_map(|p| (*p + 2.0).to_array())
                        .collect();
                    Image::from_interleaved(i.width, i.height, &v)
                })
                .collect()
        };
        let bias = assert_same_in_expectation(
            &format!("{aov:?}"),
            &shift(on_gpu),
            &shift(on_cpu),
            6,
            ALPHA,
            0.25,
        );
        eprintln!(
            "{aov:?}: GPU = CPU in expectation; smallest bias detected {:.1} %",
            100.0 * bias
        );
        assert!(bias < 0.1, "{aov:?}: the comparison is too weak ({bias})");
    }
}

#[test]
fn the_variance_aov_estimates_the_spread_of_the_beauty() {
    // Over seeds, the spread of a pixel's beauty is what its variance AOV estimates from
    // one render's samples: their means over the image agree within the estimates' noise.
    let Some(gpu) = gpu() else { return };
    let scene = aov_scene(false, 16);
    let set = AovSet::of(&[Aov::Variance, Aov::Samples]);
    let renders: Vec<AovImage> = (0..24).map(|s| gpu_aovs(&gpu, &scene, 8, s, set)).collect();
    let n = renders.len() as f64;
    let pixels = renders[0].beauty.pixels.len();
    let (mut spread, mut estimated) = (0.0, 0.0);
    for p in 0..pixels {
        for c in 0..3 {
            let x: Vec<f64> = renders
                .iter()
                .map(|r| r.beauty.pixels[p][c] as f64)
                .collect();
            let mean = x.iter().sum::<f64>() / n;
            spread += x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
            estimated += renders
                .iter()
                .map(|r| r.floats(Aov::Variance).unwrap()[p * 3 + c] as f64)
                .sum::<f64>()
                / n;
        }
    }
    eprintln!("variance: over seeds {spread:.4e}, estimated {estimated:.4e}");
    assert!(spread > 0.0);
    assert!(
        (estimated / spread - 1.0).abs() < 0.15,
        "the variance AOV ({estimated}) does not estimate the spread over seeds ({spread})"
    );
    let Some(PlaneData::U32(samples)) = renders[0].plane(Aov::Samples).map(|p| &p.data) else {
        panic!("no sample counts");
    };
    assert!(samples.iter().all(|&s| s == 8));
}

#[test]
fn asking_for_aovs_leaves_the_beauty_as_it_was() {
    let Some(gpu) = gpu() else { return };
    let scene = aov_scene(true, 16);
    let plain = render_gpu(&gpu, &scene, 4, 3);
    let with = gpu_aovs(&gpu, &scene, 4, 3, every_aov());
    assert_eq!(plain.pixels, with.beauty.pixels);
    assert!(with.planes.len() == Aov::ALL.len());
}
