use super::*;
use crate::aov::{Aov, AovSet, PlaneData};
use crate::format::test_scene::{load_str, ParseOptions};
use crate::integrator::Integrator;
use crate::render::{
    render, render_aovs, render_tile, Checkpoint, Progressive, ProgressiveOptions, RenderOptions,
    Stop, Tile,
};
use crate::scene::Scene;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

#[test]
fn pixel_error_is_the_formula_by_hand() {
    // Two passes of sums (3, 1, 0) and (5, 0.6, 0): all 32 samples sum to (8, 1.6, 0), the
    // squares of the pass sums to (34, 1.36, 0). I = (0.25, 0.05, 0); the pass means are
    // (0.1875, 0.0625, 0) and (0.3125, 0.0375, 0), whose sample variance over 2 is
    // (0.0625^2, 0.0125^2, 0), the half-buffer estimate's (I - A)^2 with A the first's mean.
    let e = pixel_error([8.0, 1.6, 0.0], [34.0, 1.36, 0.0], 32).unwrap();
    let r = 0.0625f64.powi(2) / 0.0725;
    let g = 0.0125f64.powi(2) / 0.0125;
    let want = ((r + g) / 3.0).sqrt();
    assert!((e - want).abs() < 1e-15, "{e} against {want}");
    // Four passes of sums 16, 32, 16, 32 (means 1, 2, 1, 2): I = 1.5, the means' sample
    // variance 1 / 3, over 4: V = 1 / 12.
    let e = pixel_error([96.0; 3], [2560.0; 3], 64).unwrap();
    let want = (1.0f64 / 12.0 / 2.26).sqrt();
    assert!((e - want).abs() < 1e-15, "{e} against {want}");
    // An odd number of passes, or no samples, give no estimate; equal passes no error.
    assert_eq!(pixel_error([1.0; 3], [1.0; 3], 16), None);
    assert_eq!(pixel_error([0.0; 3], [0.0; 3], 0), None);
    assert_eq!(pixel_error([6.4; 3], [10.24; 3], 64), Some(0.0));
    // A black pixel has no error: the floor keeps the denominator away from 0.
    assert_eq!(pixel_error([0.0; 3], [0.0; 3], 32), Some(0.0));
}

#[test]
fn the_squared_error_estimates_the_variance_of_the_mean() {
    // Samples uniform in [0, 1): the mean of n has variance 1 / (12 n). Over many pixels of
    // eight passes each, e^2 (I^2 + F^2) averages to it (the sample variance of the pass
    // means is unbiased; I^2 differs from 0.25 by the variance, 0.03 % of it).
    let n = 8 * PASS_SAMPLES;
    let trials = 4000;
    let mut rng = crate::sampling::Pcg32::new(7, 1);
    let mut total = 0.0;
    for _ in 0..trials {
        let (mut sum, mut squares) = (0.0f64, 0.0f64);
        for _ in 0..n / PASS_SAMPLES {
            let pass: f64 = (0..PASS_SAMPLES).map(|_| rng.next_f32() as f64).sum();
            sum += pass;
            squares += pass * pass;
        }
        let i = sum / n as f64;
        let e = pixel_error([sum; 3], [squares; 3], n).unwrap();
        total += e * e * (i * i + DARK_FLOOR * DARK_FLOOR);
    }
    let (got, want) = (total / trials as f64, 1.0 / (12.0 * n as f64));
    // Seven degrees of freedom a pixel: the mean over 4000 has a relative spread of 0.8 %.
    assert!((got / want - 1.0).abs() < 0.04, "{got} against {want}");
}

#[test]
fn settings_out_of_range_are_refused() {
    for bad in [0.0, -0.1, 1.0, 2.0, f64::NAN, f64::INFINITY] {
        let e = Adaptive::new(bad, None, 64).unwrap_err();
        assert!(e.contains("above 0 and below 1"), "{bad}: {e}");
    }
    assert!(Adaptive::new(0.05, Some(0), 64)
        .unwrap_err()
        .contains("at least 1"));
    let e = Adaptive::new(0.05, Some(128), 64).unwrap_err();
    assert_eq!(
        e,
        "the minimum samples per pixel (128) is more than the maximum (64)"
    );
    assert_eq!(Adaptive::new(0.05, None, 64).unwrap().min_spp, 32);
    assert_eq!(Adaptive::new(0.05, None, 20).unwrap().min_spp, 20);
}

/// A `w x h` state after 32 samples of every pixel, each of mean 1 and no error (two passes
/// of sum 16), but for the pixel `noisy`, whose passes sum to 24 and 8.
fn state_with_one_noisy_pixel(w: usize, h: usize, noisy: usize) -> (AdaptiveState, Vec<[f64; 3]>) {
    let a = Adaptive::new(0.05, None, 256).unwrap();
    let mut s = AdaptiveState::new(a, w * h);
    let sums = vec![[32.0; 3]; w * h];
    for p in 0..w * h {
        s.counts[p] = 32;
        s.squares[p] = [2.0 * 16.0 * 16.0; 3];
    }
    s.squares[noisy] = [24.0 * 24.0 + 8.0 * 8.0; 3];
    (s, sums)
}

#[test]
fn a_pixel_stops_only_when_its_whole_neighbourhood_has_converged() {
    let (w, h) = (9, 7);
    let noisy = 3 * w + 4;
    let (mut s, sums) = state_with_one_noisy_pixel(w, h, noisy);
    // The noisy pixel: I = 1, pass means 1.5 and 0.5, V = 0.25, e = 0.5 / sqrt(1.01); the
    // window of every pixel within one of it holds that error, the others none.
    let e = pixel_error(sums[noisy], s.squares[noisy], 32).unwrap();
    assert!((e - 0.5 / 1.01f64.sqrt()).abs() < 1e-12);
    let windows = s.window_errors(&sums, w as u32);
    for (p, &got) in windows.iter().enumerate() {
        let near = (p % w).abs_diff(4) <= 1 && (p / w).abs_diff(3) <= 1;
        assert_eq!(got, if near { e } else { 0.0 }, "pixel {p}");
    }
    s.decide(&sums, w as u32);
    // So the 3 x 3 block around the noisy pixel stays active: no converged pixel beside noise.
    for y in 0..h {
        for x in 0..w {
            let near = x.abs_diff(4) <= 1 && y.abs_diff(3) <= 1;
            assert_eq!(s.active[y * w + x], near, "({x}, {y})");
        }
    }
    assert!((s.converged_fraction() - (63.0 - 9.0) / 63.0).abs() < 1e-12);
    // Below min_spp nothing stops.
    let (mut s, sums) = state_with_one_noisy_pixel(w, h, noisy);
    s.settings.min_spp = 64;
    s.decide(&sums, w as u32);
    assert!(!s.all_converged() && s.converged_fraction() == 0.0);
}

#[test]
fn the_accumulator_decides_after_even_numbers_of_passes_only() {
    use crate::render::Accumulator;
    let (w, h) = (9, 7);
    let (state, sums) = state_with_one_noisy_pixel(w, h, 3 * w + 4);
    let mut acc = Accumulator::with_options(w as u32, h as u32, AovSet::NONE, None);
    acc.sums = sums.clone();
    acc.samples = 32;
    assert!(!acc.decide_if_due(), "no adaptive sampling, no decision");
    acc.adaptive = Some(state);
    for (samples, due) in [(0, false), (16, false), (40, false), (32, true)] {
        acc.samples = samples;
        assert_eq!(acc.decide_if_due(), due, "{samples} samples");
    }
    // The decision is the state's own: the 3 x 3 block around the noisy pixel stays.
    let a = acc.adaptive.as_ref().unwrap();
    assert_eq!(a.active.iter().filter(|a| **a).count(), 9);
}

#[test]
fn short_of_time_the_largest_errors_go_first() {
    let (w, h) = (9, 7);
    let (s, sums) = state_with_one_noisy_pixel(w, h, 3 * w + 4);
    let mask = s.largest_errors(&sums, w as u32, 9);
    // The nine windows that hold the noisy pixel.
    let chosen: Vec<usize> = (0..w * h).filter(|&p| mask[p]).collect();
    let want: Vec<usize> = (2..5)
        .flat_map(|y| (3..6).map(move |x| y * w + x))
        .collect();
    assert_eq!(chosen, want);
}

/// A scene of uneven noise: a small bright light over a diffuse floor, a glass sphere's
/// caustic, black sky.
fn uneven(spp: u32) -> Scene {
    let text = format!(
        "size 24 18\nspp {spp}\nsampler sobol\nintegrator pathtracer\nnexteventestimation mis\n\
         maxdepth 4\n\
         camera 0 1 4 0 0 0 0 1 0 45\ndiffuse 0.7 0.7 0.7\nvertex -3 -1 -3\nvertex 3 -1 -3\n\
         vertex 3 -1 3\nvertex -3 -1 3\ntri 0 1 2\ntri 0 2 3\ndiffuse 0 0 0\ntransmission 1 1 1\n\
         ior 1.5\nsphere 0.6 -0.4 0 0.5\ntransmission 0 0 0\nemission 30 30 30\n\
         sphere -0.5 1.2 0 0.1\n"
    );
    load_str("uneven.test", &text, ParseOptions::default())
        .unwrap()
        .scene
}

fn bits(img: &crate::film::Image) -> Vec<u32> {
    img.pixels
        .iter()
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

fn adaptive(target: f64, threads: usize, tile_size: u32) -> RenderOptions {
    RenderOptions {
        threads: Some(threads),
        tile_size,
        adaptive: Some(Adaptive::new(target, None, 128).unwrap()),
        aovs: AovSet::parse("samples").unwrap(),
        ..Default::default()
    }
}

#[test]
fn adaptive_renders_are_the_same_for_any_threads_tiles_and_checkpoint_split() {
    let scene = uneven(128);
    let (want, stats) = render_aovs(&scene, &adaptive(0.1, 1, 16), &|_, _| {}, None).unwrap();
    let Some(PlaneData::U32(counts)) = want.plane(Aov::Samples).map(|p| &p.data) else {
        panic!("a samples plane");
    };
    // Some pixels stopped early, others took every sample; the stats count what was taken.
    assert!(
        counts.iter().any(|&n| n < 128) && counts.contains(&128),
        "{counts:?}"
    );
    assert_eq!(stats.samples, counts.iter().map(|&n| n as u64).sum::<u64>());
    for (threads, tile) in [(2, 16), (3, 5), (4, 64)] {
        let (got, _) =
            render_aovs(&scene, &adaptive(0.1, threads, tile), &|_, _| {}, None).unwrap();
        assert!(
            bits(&got.beauty) == bits(&want.beauty),
            "{threads} threads, tiles of {tile}"
        );
        assert_eq!(got.plane(Aov::Samples), want.plane(Aov::Samples));
    }
    // Stopped after each pass in turn, through a checkpoint's bytes, resumed elsewhere.
    for stop_after in 1..=4 {
        let options = adaptive(0.1, 2, 8);
        let mut p = Progressive::new(&scene, &options).unwrap();
        let cancel = AtomicBool::new(false);
        let tiles = AtomicUsize::new(0);
        let per_pass = crate::render::tiles(24, 18, 8).len();
        let tick = |_, _| {
            if tiles.fetch_add(1, Ordering::Relaxed) + 1 == stop_after * per_pass {
                cancel.store(true, Ordering::Relaxed);
            }
        };
        p.run(&ProgressiveOptions::default(), &tick, Some(&cancel))
            .unwrap();
        let bytes = p.checkpoint().to_bytes();
        let c = Checkpoint::from_bytes("c", &bytes).unwrap();
        assert_eq!(c.acc, *p.accumulator(), "the state survives its bytes");
        let mut r = Progressive::resume(&scene, &adaptive(0.1, 3, 16), c, "c").unwrap();
        assert_eq!(
            r.run(&ProgressiveOptions::default(), &|_, _| {}, None)
                .unwrap(),
            Stop::Complete
        );
        assert!(
            bits(&r.image()) == bits(&want.beauty),
            "stopped after {stop_after} passes"
        );
    }
}

#[test]
fn an_adaptive_render_that_never_converges_is_the_uniform_render() {
    let scene = uneven(64);
    let (uniform, _) = render(&scene, &RenderOptions::default(), &|_, _| {}, None).unwrap();
    let o = RenderOptions {
        adaptive: Some(Adaptive::new(1e-9, None, 64).unwrap()),
        aovs: AovSet::parse("samples").unwrap(),
        ..Default::default()
    };
    let (got, _) = render_aovs(&scene, &o, &|_, _| {}, None).unwrap();
    assert!(bits(&got.beauty) == bits(&uniform));
    // Only black pixels among black neighbours (the sky) have no error, and they stop.
    let Some(PlaneData::U32(counts)) = got.plane(Aov::Samples).map(|p| &p.data) else {
        panic!("a samples plane");
    };
    for (p, &n) in counts.iter().enumerate() {
        assert!(
            n == 64 || uniform.pixels[p] == crate::math::Vec3::ZERO,
            "pixel {p}: {n}"
        );
    }
    assert!(counts.contains(&32) && counts.contains(&64));
}

#[test]
fn stopped_pixels_take_no_samples() {
    let scene = uneven(64);
    let integrator = Integrator::for_scene(&scene).unwrap();
    let tile = Tile {
        x0: 0,
        y0: 0,
        x1: 24,
        y1: 18,
    };
    let all = render_tile(&scene, &integrator, tile, 16..32, 64, 0, AovSet::NONE, None);
    let mask: Vec<bool> = (0..24 * 18).map(|p| p % 3 != 0).collect();
    let some = render_tile(
        &scene,
        &integrator,
        tile,
        16..32,
        64,
        0,
        AovSet::NONE,
        Some(&mask),
    );
    for (p, &active) in mask.iter().enumerate() {
        match active {
            true => assert_eq!(some.sums[p], all.sums[p], "an active pixel is unchanged"),
            false => assert_eq!(some.sums[p], [0.0; 3], "a stopped pixel has no samples"),
        }
    }
    assert!(some.rays < all.rays);
    // And its count does not grow.
    let mut acc = crate::render::Accumulator::with_options(
        24,
        18,
        AovSet::NONE,
        Some(Adaptive::new(0.1, None, 64).unwrap()),
    );
    acc.add_in_pass(&some);
    acc.end_pass(&(0..16), Some(&mask));
    let a = acc.adaptive.as_ref().unwrap();
    assert!((0..24 * 18).all(|p| a.counts[p] == if mask[p] { 16 } else { 0 }));
    let squared: Vec<[f64; 3]> = acc.sums.iter().map(|s| s.map(|v| v * v)).collect();
    assert_eq!(a.squares, squared, "one pass: the squares of its sums");
}

#[test]
fn the_stratified_sampler_is_refused() {
    let text = "size 8 8\nspp 64\ncamera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0 1\n";
    let scene = load_str("s.test", text, ParseOptions::default())
        .unwrap()
        .scene;
    let e = render(&scene, &adaptive(0.1, 1, 16), &|_, _| {}, None).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("adaptive sampling needs the Sobol sampler"),
        "{e}"
    );
}

#[test]
fn a_checkpoint_of_other_adaptive_settings_is_refused_naming_both() {
    let scene = uneven(64);
    let p = Progressive::new(&scene, &adaptive(0.1, 1, 16)).unwrap();
    let c = p.checkpoint();
    let e = Progressive::resume(&scene, &adaptive(0.05, 1, 16), c.clone(), "c.ckpt").unwrap_err();
    assert_eq!(
        e.to_string(),
        "c.ckpt: cannot resume: the checkpoint has noise target 0.1 with at least \
         32 spp (this render: noise target 0.05 with at least 32 spp)"
    );
    let uniform = RenderOptions {
        aovs: AovSet::parse("samples").unwrap(),
        ..Default::default()
    };
    let e = Progressive::resume(&scene, &uniform, c, "c.ckpt").unwrap_err();
    assert!(
        e.to_string()
            .contains("(this render: no adaptive sampling)"),
        "{e}"
    );
}

#[test]
fn a_reporting_render_counts_the_pixels_that_stopped_as_it_goes() {
    // The count the progress display reads ends at the pixels that took fewer samples than
    // the most (those stopped by the estimate), and is seen while the render runs.
    let scene = uneven(128);
    let converged = std::sync::OnceLock::<std::sync::Arc<AtomicUsize>>::new();
    let seen = AtomicUsize::new(0);
    let tick = |_, _| {
        if let Some(c) = converged.get() {
            seen.fetch_max(c.load(Ordering::Relaxed), Ordering::Relaxed);
        }
    };
    let options = adaptive(0.1, 2, 8);
    let (got, _) =
        crate::render::render_aovs_reporting(&scene, &options, &tick, None, &converged).unwrap();
    let Some(PlaneData::U32(counts)) = got.plane(Aov::Samples).map(|p| &p.data) else {
        panic!("a samples plane");
    };
    let stopped = counts.iter().filter(|&&n| n < 128).count();
    assert!(stopped > 0 && stopped < counts.len(), "{stopped}");
    let count = converged.get().expect("set under adaptive sampling");
    assert_eq!(count.load(Ordering::Relaxed), stopped);
    assert!(seen.load(Ordering::Relaxed) > 0, "counted before the end");
    // Without adaptive sampling nothing is set.
    let uniform = std::sync::OnceLock::new();
    crate::render::render_aovs_reporting(
        &scene,
        &RenderOptions::default(),
        &|_, _| {},
        None,
        &uniform,
    )
    .unwrap();
    assert!(uniform.get().is_none());
}
