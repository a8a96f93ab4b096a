//! A scene uploaded once and rendered view after view, dispatch by dispatch
//! (`session.rs`), as the viewer runs the GPU: each view's accumulation is bit for bit the
//! one-shot render of that view, however it was cut into passes or cancelled, and a scene
//! uploaded for one kernel is refused by another.

mod support;

use penumbra::aov::{Aov, AovSet};
use penumbra::scene::IntegratorKind;
use penumbra::{RenderOptions, Scene};
use penumbra_gpu::{GpuProgressive, GpuScene};
use std::sync::atomic::{AtomicBool, Ordering};
use support::*;

/// A diffuse floor, wall and sphere under a parallelogram light, a mirror and a checkered
/// ball, seen from `camera` at `width` x `height`.
fn room(camera: &str, width: u32, height: u32) -> Scene {
    let text = format!(
        "size {width} {height}\nintegrator pathtracer\nmaxdepth 3\nnexteventestimation mis\n\
         camera {camera} 0 1 0 45\n\
         quadLight -1 3.5 -1 2 0 0 0 0 2 4 4 4\nenvcolor 0.1 0.1 0.12\n\
         diffuse 0.6 0.6 0.6\nbox -6 -0.2 -3 6 0 5\nbox -6 0 -3 6 7 -2.8\n\
         diffuse 0.2 0.5 0.8\nsphere -1.4 0.7 0.5 0.7\n\
         brdf pbr\ndiffuse 0.9 0.6 0.3\nmetallic 1\nroughness 0\n\
         box -0.2 0 -1.9 1.4 2.4 -1.8\nbrdf phong\nmetallic 0\n\
         checkerboard checks 0.9 0.9 0.2 0.2 0.3 0.9 4 4\ndiffusemap checks\n\
         sphere 0.4 0.35 1.6 0.35\n"
    );
    load_text(&format!("session-{width}x{height}"), &text, width, height)
}

fn options(spp: u32, aovs: AovSet) -> RenderOptions {
    RenderOptions {
        spp: Some(spp),
        seed: 7,
        aovs,
        ..RenderOptions::default()
    }
}

#[test]
fn one_upload_renders_each_view_as_a_render_of_its_own_would() {
    let Some(gpu) = gpu() else { return };
    let first = room("0 2 7 0 0.8 0", 24, 16);
    let uploaded = GpuScene::upload(gpu.clone(), &first, penumbra_gpu::prepare(&first).unwrap())
        .unwrap_or_else(|e| panic!("{e}"));
    let aovs = AovSet::of(&[Aov::Albedo, Aov::Normal, Aov::Variance]);
    // Another camera and size after the first, then the first again, as the viewer goes.
    let views = [
        room("0 2 7 0 0.8 0", 24, 16),
        room("3 3 5 0 0.5 0", 20, 20),
        room("0 2 7 0 0.8 0", 24, 16),
    ];
    for view in &views {
        let mut run = GpuProgressive::new(&uploaded, view, &options(6, aovs)).unwrap();
        while !run.is_complete() {
            assert!(run.run_next_pass(None).unwrap());
        }
        assert_eq!(run.samples_done(), 6);
        let alone = penumbra_gpu::render(
            &gpu,
            view,
            penumbra_gpu::prepare(view).unwrap(),
            &options(6, aovs),
            &|_, _| {},
        )
        .unwrap()
        .0;
        let session = run.aov_image().unwrap();
        assert_eq!(session.planes.len(), 3);
        assert!(session == alone, "a view of the uploaded scene differs");
    }
}

#[test]
fn a_cancelled_pass_keeps_its_whole_dispatches_and_goes_on_to_the_same_image() {
    let Some(gpu) = gpu() else { return };
    let scene = room("0 2 7 0 0.8 0", 16, 16);
    let uploaded = GpuScene::upload(gpu.clone(), &scene, penumbra_gpu::prepare(&scene).unwrap())
        .unwrap_or_else(|e| panic!("{e}"));
    let pixels = 16 * 16;
    // Two samples per pixel a dispatch: 20 spp take ten dispatches, two passes.
    let run = |spp| {
        GpuProgressive::new(&uploaded, &scene, &options(spp, AovSet::default()))
            .unwrap()
            .with_dispatch_samples(2 * pixels)
    };
    let mut straight = run(20);
    while !straight.is_complete() {
        straight.run_dispatch().unwrap();
    }
    let cancel = AtomicBool::new(true);
    let mut cut = run(20);
    assert!(!cut.run_next_pass(Some(&cancel)).unwrap());
    assert_eq!(
        cut.samples_done(),
        0,
        "a pass cancelled before it began did something"
    );
    cancel.store(false, Ordering::SeqCst);
    cut.run_dispatch().unwrap();
    cut.run_dispatch().unwrap();
    let after_two = cut.aov_image().unwrap().beauty;
    let mut four = run(4);
    four.run_next_pass(None).unwrap();
    assert_eq!(four.samples_done(), 4);
    assert!(
        after_two == four.aov_image().unwrap().beauty,
        "the accumulation after two dispatches is not the 4-spp render"
    );
    assert!(cut.run_next_pass(Some(&cancel)).unwrap());
    assert_eq!(cut.samples_done(), 20, "a pass ends at 16 spp or more");
    assert!(cut.is_complete());
    assert!(cut.aov_image().unwrap() == straight.aov_image().unwrap());
    assert_eq!(cut.stats().samples, 20 * pixels);
}

#[test]
fn a_scene_uploaded_for_one_kernel_is_refused_by_another() {
    let Some(gpu) = gpu() else { return };
    let mut scene = room("0 2 7 0 0.8 0", 8, 8);
    let uploaded = GpuScene::upload(gpu, &scene, penumbra_gpu::prepare(&scene).unwrap())
        .unwrap_or_else(|e| panic!("{e}"));
    scene.settings.integrator = IntegratorKind::Direct;
    let refused = GpuProgressive::new(&uploaded, &scene, &options(1, AovSet::default()));
    let message = refused
        .err()
        .expect("the direct kernel took the path tracer's upload");
    assert!(
        message.to_string().contains("uploaded for the path kernel"),
        "{message}"
    );
}
