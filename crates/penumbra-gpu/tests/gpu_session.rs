//! A scene uploaded once and rendered view after view, dispatch by dispatch
//! (`session.rs`), as the viewer runs the GPU: each view's accumulation is bit for bit the
//! one-shot render of that view, however its samples were split into dispatches (bands of
//! rows, sizes fitted to a time) or its passes cancelled, and a scene uploaded for one kernel
//! is refused by another.

mod support;

use penumbra::aov::{Aov, AovSet};
use penumbra::scene::IntegratorKind;
use penumbra::{RenderOptions, Scene};
use penumbra_gpu::{GpuProgressive, GpuScene, StopWhen};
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
fn the_dispatches_split_nothing_and_a_cancelled_pass_goes_on_from_them() {
    let Some(gpu) = gpu() else { return };
    let scene = room("0 2 7 0 0.8 0", 16, 16);
    let uploaded = GpuScene::upload(gpu.clone(), &scene, penumbra_gpu::prepare(&scene).unwrap())
        .unwrap_or_else(|e| panic!("{e}"));
    let aovs = AovSet::of(&[Aov::Albedo, Aov::Variance]);
    let run = |spp| GpuProgressive::new(&uploaded, &scene, &options(spp, aovs)).unwrap();
    // All 20 samples in one dispatch.
    let mut whole = run(20);
    whole.run_dispatch().unwrap();
    assert!(whole.is_complete());
    let want = whole.aov_image().unwrap();
    // Bands of 8 rows of one sample: two dispatches a sample, forty in all.
    let mut banded = run(20).with_dispatch_samples(16);
    let cancel = AtomicBool::new(true);
    assert!(!banded.run_next_pass(Some(&cancel)).unwrap());
    assert_eq!(
        banded.samples_done(),
        0,
        "a pass cancelled before it began did something"
    );
    cancel.store(false, Ordering::SeqCst);
    banded.run_dispatch().unwrap();
    assert_eq!(banded.samples_done(), 0, "half the rows made a sample");
    assert!(banded.aov_image().is_err(), "half a sample was read back");
    banded.run_dispatch().unwrap();
    assert_eq!(banded.samples_done(), 1);
    banded.run_dispatch().unwrap();
    // A pass goes on from the band it stopped at, to whole samples.
    assert!(banded.run_next_pass(Some(&cancel)).unwrap());
    assert_eq!(banded.samples_done(), 17, "a pass ends at 16 spp or more");
    // Stopped after whole samples, it is the render at that spp (the samples do not depend
    // on the spp asked for but for one).
    let mut seventeen = run(17);
    seventeen.run_dispatch().unwrap();
    assert!(banded.aov_image().unwrap() == seventeen.aov_image().unwrap());
    assert!(banded.run_next_pass(None).unwrap());
    assert!(banded.is_complete());
    assert!(
        banded.aov_image().unwrap() == want,
        "bands changed the sums"
    );
    // Three samples of every pixel a dispatch, summed on from the sums before.
    let mut threes = run(20).with_dispatch_samples(3 * 16 * 16);
    while !threes.is_complete() {
        threes.run_dispatch().unwrap();
    }
    assert!(
        threes.aov_image().unwrap() == want,
        "three a dispatch changed the sums"
    );
    // Dispatches sized to a time, as the viewer's, from one sample up.
    let mut timed = run(20)
        .with_dispatch_samples(16 * 16)
        .with_dispatch_time(std::time::Duration::from_millis(2));
    while !timed.is_complete() {
        timed.run_dispatch().unwrap();
    }
    assert!(
        timed.aov_image().unwrap() == want,
        "timed dispatches changed the sums"
    );
    assert_eq!(timed.stats().samples, 20 * 16 * 16);
    // And the one-shot render is the same.
    let alone = penumbra_gpu::render(
        &gpu,
        &scene,
        penumbra_gpu::prepare(&scene).unwrap(),
        &options(20, aovs),
        &|_, _| {},
    )
    .unwrap()
    .0;
    assert!(alone == want);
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

#[test]
fn a_stopped_render_is_the_render_at_the_whole_samples_it_took() {
    let Some(gpu) = gpu() else { return };
    let scene = room("0 2 7 0 0.8 0", 64, 64);
    let prepare = || penumbra_gpu::prepare(&scene).unwrap();
    // Stopped before it began: it takes its first dispatch (16 of 4096 pixels' samples at
    // 2^16 path samples), then stops.
    let interrupt = AtomicBool::new(true);
    let stop = StopWhen {
        interrupt: Some(&interrupt),
        ..StopWhen::default()
    };
    let opts = options(1000, AovSet::default());
    let (image, stats) =
        penumbra_gpu::render_until(&gpu, &scene, prepare(), &opts, &|_, _| {}, stop).unwrap();
    assert!(stats.spp >= 2 && stats.spp < 1000, "{}", stats.spp);
    assert_eq!(stats.samples, stats.spp as u64 * 64 * 64);
    let at = options(stats.spp, AovSet::default());
    let want = penumbra_gpu::render(&gpu, &scene, prepare(), &at, &|_, _| {}).unwrap();
    assert!(image == want.0, "stopped at {} spp", stats.spp);
    assert_eq!(want.1.spp, stats.spp);
}
