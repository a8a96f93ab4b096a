//! A scene uploaded once and rendered view after view, dispatch by dispatch
//! (`session.rs`), as the viewer runs the GPU: each view's accumulation is bit for bit the
//! one-shot render of that view, however its samples were split into dispatches (bands of
//! rows, sizes fitted to a time) or its passes cancelled, or stopped and resumed from a
//! checkpoint, and a scene uploaded for one kernel is refused by another. Adaptive sampling
//! stops pixels after whole decisions, each stopped pixel the uniform render's at its count.

mod support;

use penumbra::aov::{Aov, AovSet};
use penumbra::render::RenderId;
use penumbra::scene::IntegratorKind;
use penumbra::{RenderOptions, Scene};
use penumbra_gpu::{Checkpointing, GpuCheckpoint, GpuProgressive, GpuScene, StopWhen};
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

/// `scene` flattened and uploaded to `gpu`.
fn upload(gpu: &std::sync::Arc<penumbra_gpu::Gpu>, scene: &Scene) -> GpuScene {
    GpuScene::upload(gpu.clone(), scene, penumbra_gpu::prepare(scene).unwrap())
        .unwrap_or_else(|e| panic!("{e}"))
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
    let uploaded = upload(&gpu, &first);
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
    let uploaded = upload(&gpu, &scene);
    let aovs = AovSet::of(&[Aov::Albedo, Aov::Variance]);
    let run = |spp| GpuProgressive::new(&uploaded, &scene, &options(spp, aovs)).unwrap();
    // All 20 samples in one dispatch (on a CPU adapter, one a dispatch:
    // `Gpu::samples_per_thread`).
    let mut whole = run(20);
    while !whole.is_complete() {
        whole.run_dispatch().unwrap();
    }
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
    while !seventeen.is_complete() {
        seventeen.run_dispatch().unwrap();
    }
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
    let uploaded = upload(&gpu, &scene);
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
    // 2^16 path samples; on a CPU adapter one) and at least two samples, then stops.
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

#[test]
fn a_render_resumed_from_its_checkpoints_is_the_render_never_stopped() {
    let Some(gpu) = gpu() else { return };
    let scene = room("0 2 7 0 0.8 0", 16, 16);
    let uploaded = upload(&gpu, &scene);
    let aovs = AovSet::of(&[Aov::Albedo, Aov::Depth, Aov::Object, Aov::Variance]);
    let opts = options(9, aovs);
    let id = RenderId::new(&scene, 9, 7);
    let run = || GpuProgressive::new(&uploaded, &scene, &opts).unwrap();
    let mut straight = run().with_dispatch_samples(9 * 256);
    while !straight.is_complete() {
        straight.run_dispatch().unwrap();
    }
    let want = straight.aov_image().unwrap();
    // Stopped after 2, then after 5, each time through the file's bytes, in bands of rows.
    let mut c = None::<GpuCheckpoint>;
    for stop_at in [2, 5, 9] {
        let mut r = run().with_dispatch_samples(128);
        if let Some(c) = &c {
            let back = GpuCheckpoint::from_bytes("c", &c.to_bytes()).unwrap();
            back.check("c", &id, aovs, None).unwrap();
            r.resume(&back).unwrap();
        }
        while r.samples_done() < stop_at {
            r.run_whole_samples().unwrap();
        }
        if stop_at < 9 {
            r.run_dispatch().unwrap();
            assert!(r.checkpoint(id).is_err(), "half a sample was saved");
            r.run_whole_samples().unwrap();
            let saved = r.checkpoint(id).unwrap();
            assert_eq!(saved.samples, stop_at + 1);
            assert_eq!(
                r.stats().samples,
                (stop_at + 1 - c.map_or(0, |c| c.samples)) as u64 * 256
            );
            c = Some(saved);
        } else {
            assert!(r.is_complete());
            assert!(r.aov_image().unwrap() == want, "resuming changed the image");
        }
    }
    // A checkpoint goes into a render that has not begun, of its size and AOVs only.
    let c = c.unwrap();
    let mut begun = run();
    begun.run_dispatch().unwrap();
    assert!(begun.resume(&c).is_err());
    let other = GpuProgressive::new(&uploaded, &scene, &options(9, AovSet::default()));
    assert!(other.unwrap().resume(&c).is_err());

    // render_checkpointed: saves as it goes, and a stopped render's state goes on. Stopped
    // at once, it takes its first dispatch (256 samples of each of the 256 pixels at 2^16
    // path samples; on a CPU adapter one, and one more) of 300.
    let opts = options(300, AovSet::default());
    let mut straight = GpuProgressive::new(&uploaded, &scene, &opts)
        .unwrap()
        .with_dispatch_samples(300 * 256);
    while !straight.is_complete() {
        straight.run_dispatch().unwrap();
    }
    let want = straight.aov_image().unwrap();
    let dir = std::env::temp_dir().join(format!("penumbra-gpu-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("r.ckpt");
    let interrupt = AtomicBool::new(true);
    let stop = StopWhen {
        interrupt: Some(&interrupt),
        ..StopWhen::default()
    };
    let saving = Checkpointing {
        save_to: Some(&path),
        ..Checkpointing::default()
    };
    let prepare = || penumbra_gpu::prepare(&scene).unwrap();
    let first =
        penumbra_gpu::render_checkpointed(&gpu, &scene, prepare(), &opts, &|_, _| {}, stop, saving)
            .unwrap();
    let unfinished = first.unfinished.expect("a stopped render keeps its state");
    assert_eq!(
        GpuCheckpoint::read(&path).unwrap(),
        unfinished,
        "the saved file"
    );
    let resumed = Checkpointing {
        resume: Some(unfinished),
        ..Checkpointing::default()
    };
    let rest = penumbra_gpu::render_checkpointed(
        &gpu,
        &scene,
        prepare(),
        &opts,
        &|_, _| {},
        StopWhen::default(),
        resumed,
    )
    .unwrap();
    assert!(rest.unfinished.is_none());
    assert_eq!(rest.stats.spp, 300);
    assert_eq!(
        rest.stats.samples,
        (300 - first.stats.spp) as u64 * 256,
        "the resumed samples were counted"
    );
    assert!(
        rest.image == want,
        "render_checkpointed's resume changed the image"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn many_samples_a_dispatch_are_the_samples_one_by_one() {
    // Mesa's llvmpipe ends a thread's loops once they have run 65535 iterations in all,
    // about 130 samples of this scene: a CPU adapter must take fewer a thread, and tells
    // where it cut them all the same.
    let Some(gpu) = gpu() else { return };
    let scene = room("0 2 7 0 0.8 0", 16, 16);
    let uploaded = upload(&gpu, &scene);
    let opts = options(300, AovSet::default());
    let image = |per_pixel: u64| {
        let mut r = GpuProgressive::new(&uploaded, &scene, &opts)
            .unwrap()
            .with_dispatch_samples(per_pixel * 256);
        while !r.is_complete() {
            r.run_dispatch().unwrap();
        }
        r.aov_image().unwrap()
    };
    let one_by_one = image(1);
    assert!(
        image(300) == one_by_one,
        "300 samples a dispatch differ from 300 dispatches"
    );
    // Made to take all 300 in one dispatch, a CPU adapter cuts the paths: an error, not a
    // wrong image (elsewhere, the same image).
    let mut forced = GpuProgressive::new(&uploaded, &scene, &opts)
        .unwrap()
        .with_samples_per_thread(300)
        .with_dispatch_samples(300 * 256);
    while !forced.is_complete() {
        forced.run_dispatch().unwrap();
    }
    match (gpu.adapter.is_cpu, forced.aov_image()) {
        (true, Err(e)) => assert!(e.to_string().contains("65535"), "{e}"),
        (true, Ok(_)) => panic!("the cut paths went unseen"),
        (false, got) => assert!(got.unwrap() == one_by_one),
    }
    assert!(forced.checkpoint(RenderId::new(&scene, 300, 7)).is_err() == gpu.adapter.is_cpu);
}

/// `options` sampling adaptively to `target` (at least 32 samples a pixel).
fn adaptive(spp: u32, target: f64, aovs: AovSet) -> RenderOptions {
    RenderOptions {
        adaptive: Some(penumbra::render::Adaptive::new(target, None, spp).unwrap()),
        ..options(spp, aovs)
    }
}

/// The render of `opts` on `uploaded` in dispatches of `per_pixel` samples of every pixel.
fn accumulate(
    uploaded: &GpuScene,
    scene: &Scene,
    opts: &RenderOptions,
    per_pixel: u64,
) -> penumbra::aov::AovImage {
    let pixels = (scene.settings.width * scene.settings.height) as u64;
    let mut r = GpuProgressive::new(uploaded, scene, opts)
        .unwrap()
        .with_dispatch_samples(per_pixel * pixels);
    while !r.is_complete() {
        r.run_dispatch().unwrap();
    }
    r.aov_image().unwrap()
}

#[test]
fn adaptive_sampling_stops_pixels_where_the_uniform_render_would_be() {
    let Some(gpu) = gpu() else { return };
    let scene = room("0 2 7 0 0.8 0", 16, 16);
    let uploaded = upload(&gpu, &scene);
    let samples = AovSet::of(&[Aov::Samples]);
    let uniform =
        [32, 64, 96, 128].map(|n| accumulate(&uploaded, &scene, &options(n, samples), 128));
    // A target no pixel meets: the uniform render, bit for bit.
    let never = accumulate(&uploaded, &scene, &adaptive(128, 1e-9, samples), 128);
    assert!(
        never == uniform[3],
        "the adaptive bookkeeping changed the sums"
    );
    // A loose one: pixels stop at 32, 64 or 96 samples, each then the uniform render's pixel
    // at its count, and the dispatches' sizes change nothing.
    let loose = adaptive(128, 0.08, samples);
    let image = accumulate(&uploaded, &scene, &loose, 128);
    assert!(
        accumulate(&uploaded, &scene, &loose, 7) == image,
        "the split changed the image"
    );
    assert!(
        accumulate(&uploaded, &scene, &loose, 1) == image,
        "the split changed the image"
    );
    let penumbra::aov::PlaneData::U32(counts) = &image.planes[0].data else {
        panic!("samples are not counts");
    };
    let mut stopped = 0;
    for (p, &n) in counts.iter().enumerate() {
        let k = match n {
            32 => 0,
            64 => 1,
            96 => 2,
            128 => 3,
            n => panic!("pixel {p} took {n} samples"),
        };
        stopped += (k < 3) as usize;
        assert_eq!(
            image.beauty.pixels[p], uniform[k].beauty.pixels[p],
            "pixel {p} at {n}"
        );
    }
    assert!(
        stopped > 0 && stopped < counts.len(),
        "{stopped} of {} stopped",
        counts.len()
    );
}

#[test]
fn an_adaptive_render_resumed_from_its_checkpoint_is_the_render_never_stopped() {
    let Some(gpu) = gpu() else { return };
    let scene = room("0 2 7 0 0.8 0", 16, 16);
    let uploaded = upload(&gpu, &scene);
    let opts = adaptive(128, 0.08, AovSet::of(&[Aov::Samples, Aov::Albedo]));
    let want = accumulate(&uploaded, &scene, &opts, 128);
    let id = RenderId::new(&scene, 128, 7);
    // Stopped after 70 samples (two decisions and some of a pass), through the file's bytes.
    let mut first = GpuProgressive::new(&uploaded, &scene, &opts)
        .unwrap()
        .with_dispatch_samples(256);
    while first.samples_done() < 70 && !first.is_complete() {
        first.run_dispatch().unwrap();
    }
    let stopped = first.converged_fraction().unwrap();
    assert!(
        stopped > 0.0 && stopped < 1.0,
        "{stopped} stopped by 70 samples"
    );
    let c = GpuCheckpoint::from_bytes("c", &first.checkpoint(id).unwrap().to_bytes()).unwrap();
    assert!(
        c.check("c", &id, opts.aovs, None).is_err(),
        "adaptive settings unchecked"
    );
    c.check("c", &id, opts.aovs, opts.adaptive).unwrap();
    let mut rest = GpuProgressive::new(&uploaded, &scene, &opts).unwrap();
    rest.resume(&c).unwrap();
    assert_eq!(rest.converged_fraction(), first.converged_fraction());
    while !rest.is_complete() {
        rest.run_dispatch().unwrap();
    }
    assert!(
        rest.aov_image().unwrap() == want,
        "resuming changed the adaptive render"
    );
    let mut uniform = GpuProgressive::new(&uploaded, &scene, &options(128, AovSet::default()));
    assert!(
        uniform.as_mut().unwrap().resume(&c).is_err(),
        "an adaptive checkpoint went into a uniform render"
    );
}
