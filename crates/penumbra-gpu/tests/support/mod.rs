//! What the GPU tests share: a device or a logged skip, scenes loaded small, and the
//! statistics of comparing two renderers by block means or pixel by pixel. Each test file
//! uses some of them.
#![allow(dead_code)]

use penumbra::format::overrides::Overrides;
use penumbra::format::scene_file;
use penumbra::format::test_scene::ParseOptions;
use penumbra::math::{Ray, Vec3};
use penumbra::{Image, RenderOptions, Scene};
use penumbra_gpu::layout::{prim_kind, GpuRay, NONE};
use penumbra_gpu::trace::Tracer;
use penumbra_gpu::upload::DeviceScene;
use penumbra_gpu::Gpu;
use std::path::Path;
use std::sync::Arc;

/// A device on any adapter (lavapipe here), shared by the tests of one binary, or `None`
/// after a logged skip ([`penumbra_gpu::test_support::device`]).
pub fn gpu() -> Option<Arc<Gpu>> {
    penumbra_gpu::test_support::device()
}

/// The scene at `path`, `width` x `height`.
pub fn load(path: &Path, width: u32, height: u32) -> Scene {
    let overrides = Overrides {
        size: Some((width, height)),
        ..Overrides::default()
    };
    scene_file::load(path, ParseOptions::default(), &overrides, |_| {})
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .scene
}

/// `text` written to a scratch file of this call's own (tests running at once may load the
/// same `name`) and loaded as [`load`] does.
pub fn load_text(name: &str, text: &str, width: u32, height: u32) -> Scene {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!(
        "penumbra-gpu-test-{}-{call}-{name}.test",
        std::process::id()
    ));
    std::fs::write(&path, text).unwrap();
    let scene = load(&path, width, height);
    let _ = std::fs::remove_file(&path);
    scene
}

/// The GPU render of `scene` at `spp` with `seed`.
pub fn render_gpu(gpu: &Arc<Gpu>, scene: &Scene, spp: u32, seed: u64) -> Image {
    let data = penumbra_gpu::prepare(scene).unwrap_or_else(|e| panic!("{e}"));
    let options = RenderOptions {
        spp: Some(spp),
        seed,
        ..RenderOptions::default()
    };
    penumbra_gpu::render(gpu, scene, data, &options, &|_, _| {})
        .unwrap_or_else(|e| panic!("{e}"))
        .0
        .beauty
}

/// The CPU render of `scene` at `spp` with `seed`.
pub fn render_cpu(scene: &Scene, spp: u32, seed: u64) -> Image {
    let options = RenderOptions {
        spp: Some(spp),
        seed,
        ..RenderOptions::default()
    };
    penumbra::render(scene, &options, &|_, _| {}, None)
        .unwrap()
        .0
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, nine terms; about 15 digits).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// P(T > t) for Student's t with `nu` degrees of freedom (Simpson's rule over the tail).
fn t_tail(t: f64, nu: f64) -> f64 {
    let c = (ln_gamma((nu + 1.0) / 2.0) - ln_gamma(nu / 2.0)).exp()
        / (nu * std::f64::consts::PI).sqrt();
    let pdf = |x: f64| c * (1.0 + x * x / nu).powf(-(nu + 1.0) / 2.0);
    let (a, b, n) = (t, t + 400.0, 40_000);
    let h = (b - a) / n as f64;
    let mut s = pdf(a) + pdf(b);
    for i in 1..n {
        s += pdf(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// The t such that P(|T| > t) = `p` (two-sided), by bisection.
pub fn t_critical(p: f64, nu: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 100.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if 2.0 * t_tail(mid, nu) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Mean and variance (unbiased) of `x`.
pub fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    (m, v)
}

/// The mean of channel `c` over the `block` x `block` pixels at block (bx, by).
pub fn block_mean(image: &Image, block: u32, bx: u32, by: u32, c: usize) -> f64 {
    let mut s = 0.0;
    for y in by * block..(by + 1) * block {
        for x in bx * block..(bx + 1) * block {
            s += image.get(x, y)[c] as f64;
        }
    }
    s / (block * block) as f64
}

/// The relative difference allowed between two noise-free blocks (f32 against f64 sums).
const NOISE_FREE_TOLERANCE: f64 = 1e-5;

/// Compares the renders `a` and `b` (independent renders of one scene by two renderers,
/// several seeds each) block by block and channel by channel with Welch's t test, at a
/// familywise false-alarm rate of `alpha` (Bonferroni over blocks and channels). Panics
/// naming the first block that differs; returns the largest relative bias the test would
/// detect (its critical difference over the block's mean) among blocks whose mean is at
/// least `bright` times the brightest block's (dark blocks have large relative noise).
pub fn assert_same_in_expectation(
    what: &str,
    a: &[Image],
    b: &[Image],
    block: u32,
    alpha: f64,
    bright: f64,
) -> f64 {
    let (w, h) = (a[0].width / block, a[0].height / block);
    let tests = (w * h * 3) as f64;
    let mut found = Vec::new();
    for by in 0..h {
        for bx in 0..w {
            for c in 0..3 {
                let ma: Vec<f64> = a.iter().map(|i| block_mean(i, block, bx, by, c)).collect();
                let mb: Vec<f64> = b.iter().map(|i| block_mean(i, block, bx, by, c)).collect();
                let (xa, va) = mean_var(&ma);
                let (xb, vb) = mean_var(&mb);
                let (sa, sb) = (va / ma.len() as f64, vb / mb.len() as f64);
                let se = (sa + sb).sqrt();
                if se == 0.0 {
                    // Equal but for rounding: the GPU sums a pixel's samples in f32, the CPU in
                    // f64, which for the few thousand samples a test takes differ by far less
                    // than this (a few ulps a sample).
                    assert!(
                        (xa - xb).abs() <= NOISE_FREE_TOLERANCE * xa.abs().max(xb.abs()),
                        "{what}: block ({bx}, {by}) channel {c}: noise-free but different: \
                         {xa} against {xb}"
                    );
                    continue;
                }
                let nu = (sa + sb).powi(2)
                    / (sa * sa / (ma.len() - 1) as f64 + sb * sb / (mb.len() - 1) as f64);
                let critical = t_critical(alpha / tests, nu);
                let t = (xa - xb) / se;
                assert!(
                    t.abs() < critical,
                    "{what}: block ({bx}, {by}) channel {c}: {xa} against {xb}, t = {t:.2} \
                     beyond {critical:.2} (familywise alpha {alpha}, {tests} tests)"
                );
                found.push((0.5 * (xa + xb), critical * se));
            }
        }
    }
    let brightest = found.iter().map(|f| f.0).fold(0.0, f64::max);
    assert!(
        brightest > 0.0,
        "{what}: no block had noise to compare: the test would detect nothing"
    );
    found
        .iter()
        .filter(|f| f.0 >= bright * brightest && f.0 > 0.0)
        .map(|f| f.1 / f.0)
        .fold(0.0, f64::max)
}

#[test]
fn the_t_quantile_matches_tables() {
    // Two-sided 5 % and 1 % points of Student's t (any statistics table).
    for (p, nu, t) in [
        (0.05, 10.0, 2.228),
        (0.01, 5.0, 4.032),
        (0.05, 1000.0, 1.962),
    ] {
        let got = t_critical(p, nu);
        assert!((got - t).abs() < 2e-3, "t({p}, {nu}) = {got}, tables {t}");
    }
}

/// The familywise false-alarm rate of each comparison.
pub const ALPHA: f64 = 1e-3;

/// Renders `scene` `seeds` times on each device at `spp` and compares them by blocks of
/// `block` pixels; returns the smallest relative bias the comparison detects.
pub fn compare(
    what: &str,
    scene: &penumbra::Scene,
    spp: u32,
    seeds: u64,
    block: u32,
) -> Option<f64> {
    let gpu = gpu()?;
    Some(compare_on(&gpu, what, scene, (spp, seeds, block)).0)
}

/// [`compare`] on `gpu` at (spp, seeds, block), with the CPU renders, for changed uploads
/// to be compared with them too.
pub fn compare_on(
    gpu: &Arc<Gpu>,
    what: &str,
    scene: &penumbra::Scene,
    (spp, seeds, block): (u32, u64, u32),
) -> (f64, Vec<Image>) {
    let on_gpu: Vec<_> = (0..seeds).map(|s| render_gpu(gpu, scene, spp, s)).collect();
    let on_cpu: Vec<_> = (0..seeds)
        .map(|s| render_cpu(scene, spp, 1000 + s))
        .collect();
    let bias = assert_same_in_expectation(what, &on_gpu, &on_cpu, block, ALPHA, 0.25);
    eprintln!(
        "{what}: GPU = CPU in expectation; smallest bias detected {:.1} %",
        100.0 * bias
    );
    (bias, on_cpu)
}

/// A small equirectangular map written as EXR: a sky that brightens toward +Y and a sun of
/// a few texels, so that importance sampling and the orientation both matter.
pub fn write_sky(path: &std::path::Path) {
    let (w, h) = (32u32, 16u32);
    let mut values = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let sky = 0.2 + 0.6 * (1.0 - y as f32 / h as f32);
            let sun = if (5..7).contains(&x) && (3..5).contains(&y) {
                40.0
            } else {
                0.0
            };
            values.extend([sky * 0.6 + sun, sky * 0.8 + sun * 0.9, sky + sun * 0.7]);
        }
    }
    let image = penumbra::Image::from_interleaved(w, h, &values);
    penumbra::film::OutputFile::create(path)
        .unwrap()
        .write_image(&image, penumbra::film::ImageFormat::Exr, 1.0)
        .unwrap();
}

/// A coarse UV sphere of `rings` x `segments` facets with its exact normals at the vertices
/// (`vertexnormal` + `trinormal`), so that shading and geometric normals differ visibly.
pub fn smooth_sphere(rings: u32, segments: u32) -> String {
    let mut s = format!("maxverts {}\n", (rings + 1) * (segments + 1));
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let n = penumbra::math::Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            s += &format!(
                "vertexnormal {} {} {} {} {} {}\n",
                n.x, n.y, n.z, n.x, n.y, n.z
            );
        }
    }
    let at = |i: u32, j: u32| i * (segments + 1) + j;
    let position = |k: u32| {
        let (i, j) = (k / (segments + 1), k % (segments + 1));
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        let phi = std::f32::consts::TAU * j as f32 / segments as f32;
        penumbra::math::Vec3::new(
            theta.sin() * phi.cos(),
            theta.cos(),
            theta.sin() * phi.sin(),
        )
    };
    // Wound counter-clockwise seen from outside, so that glass has its inside inside.
    let mut tri = |a: u32, b: u32, c: u32| {
        let (pa, pb, pc) = (position(a), position(b), position(c));
        let outward = (pb - pa).cross(pc - pa).dot(pa + pb + pc) > 0.0;
        let (b, c) = if outward { (b, c) } else { (c, b) };
        s += &format!("trinormal {a} {b} {c}\n");
    };
    for i in 0..rings {
        for j in 0..segments {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if i > 0 {
                tri(a, d, c);
            }
            if i + 1 < rings {
                tri(a, c, b);
            }
        }
    }
    s
}

/// The relative difference (to 1 below 1) that rounding alone may make in a pixel's channel:
/// the camera's affine ray map, hit points as o + t d rather than the CPU's reprojection, and
/// WGSL's `pow`, `acos` and `normalize` against Rust's, compounded over a few mirror bounces.
pub const ROUNDING: f32 = 1e-4;

/// The share of pixels allowed beyond [`ROUNDING`]: silhouette and shadow-edge pixels, where
/// a rounding of the ray decides what it hits.
pub const EDGE_SHARE: f64 = 0.01;

/// Asserts that `gpu` is `cpu` pixel by pixel to [`ROUNDING`] but for at most [`EDGE_SHARE`]
/// of the pixels, and that `cpu` is not black (a test of nothing); returns the count of
/// pixels beyond the tolerance.
pub fn assert_per_pixel(what: &str, gpu: &Image, cpu: &Image) -> usize {
    assert_eq!((gpu.width, gpu.height), (cpu.width, cpu.height));
    let mut differ = 0;
    let mut worst = (0.0f32, 0usize);
    for (i, (g, c)) in gpu.pixels.iter().zip(&cpu.pixels).enumerate() {
        // A NaN or infinity on either side is as far off as can be (max_element skips NaN).
        let excess = if g.is_finite() && c.is_finite() {
            (*g - *c).abs().max_element() / c.abs().max_element().max(1.0)
        } else {
            f32::INFINITY
        };
        if excess > ROUNDING {
            differ += 1;
        }
        if excess > worst.0 {
            worst = (excess, i);
        }
    }
    let n = cpu.pixels.len();
    let mean = cpu
        .pixels
        .iter()
        .map(|p| p.element_sum() as f64)
        .sum::<f64>()
        / n as f64;
    assert!(mean > 1e-3, "{what}: the CPU image is black ({mean})");
    let (w, i) = worst;
    let at = (i as u32 % cpu.width, i as u32 / cpu.width);
    eprintln!(
        "{what}: {differ} of {n} pixels beyond {ROUNDING}; worst {w:.2e} at {at:?} \
         (GPU {} CPU {})",
        gpu.pixels[i], cpu.pixels[i]
    );
    assert!(
        differ as f64 <= EDGE_SHARE * n as f64,
        "{what}: {differ} of {n} pixels differ beyond rounding; worst {w} at {at:?}: GPU {} \
         against CPU {}",
        gpu.pixels[i],
        cpu.pixels[i]
    );
    differ
}

/// Rays from a sphere about `scene`'s bounds toward points inside them.
pub fn rays_into(scene: &Scene, n: usize) -> Vec<Ray> {
    let b = scene.bounds();
    let (centre, radius) = ((b.min + b.max) * 0.5, (b.max - b.min).length());
    let mut rng = penumbra::sampling::Pcg32::new(7, 11);
    let mut u = || rng.next_f32();
    (0..n)
        .map(|_| {
            let z = 2.0 * u() - 1.0;
            let phi = std::f32::consts::TAU * u();
            let r = (1.0 - z * z).max(0.0).sqrt();
            let origin = centre + Vec3::new(r * phi.cos(), r * phi.sin(), z) * radius;
            let target = b.min + (b.max - b.min) * Vec3::new(u(), u(), u());
            Ray::new(origin, target - origin)
        })
        .collect()
}

/// The GPU tree's nearest hits against `Scene::intersect` for `n` rays into `scene`: hit or
/// miss alike, and where both hit, at the same distance (to 1e-4 of it) on the same
/// primitive (a shape's part riding in u, as the CPU's hit names it), but for ties at shared
/// edges, where the two tests round differently.
pub fn conforms(what: &str, scene: &Scene, n: usize) {
    conforms_at(what, scene, n, 0.0);
}

/// [`conforms`] for rays cast at `time` (moving objects where they are then).
pub fn conforms_at(what: &str, scene: &Scene, n: usize, time: f32) {
    let Some(gpu) = gpu() else { return };
    let data = penumbra_gpu::scene::SceneData::from_scene(scene).unwrap();
    let device = DeviceScene::new(&gpu, data).unwrap();
    let tracer = Tracer::new(&gpu, &device).unwrap();
    let rays: Vec<Ray> = rays_into(scene, n)
        .into_iter()
        .map(|r| r.at_time(time))
        .collect();
    let gpu_rays: Vec<GpuRay> = rays.iter().map(GpuRay::from).collect();
    let hits = tracer.trace_at(&gpu_rays, time).unwrap();
    let (mut hit_count, mut disagree, mut ties) = (0, 0, 0);
    for (ray, g) in rays.iter().zip(&hits) {
        match (scene.intersect(ray), g.prim) {
            (None, NONE) => {}
            (Some(c), p) if p != NONE => {
                hit_count += 1;
                let (object, prim) = device.data.origin[p as usize];
                let prim = match device.data.prims[p as usize].shape_kind() >= prim_kind::CYLINDER {
                    true => g.u as u32,
                    false => prim,
                };
                if (g.t - c.t).abs() > 1e-4 * c.t {
                    disagree += 1;
                } else if (object, prim) != (c.object, c.prim) {
                    ties += 1;
                }
            }
            _ => disagree += 1,
        }
    }
    eprintln!("{what}: {disagree} of {n} rays disagree, {ties} ties ({hit_count} hits)");
    // Edge and silhouette rays may round to a hit in one test and a miss in the other.
    assert!(
        disagree * 2000 <= n,
        "{what}: {disagree} of {n} rays disagree ({hit_count} hits)"
    );
    assert!(
        ties * 200 <= hit_count,
        "{what}: {ties} of {hit_count} hits on another primitive at the same distance"
    );
    assert!(
        hit_count * 10 > n,
        "{what}: too few hits ({hit_count}) to test much"
    );
}
