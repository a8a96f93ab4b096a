//! `lightselection bvh` against `lightselection power` on a scene of many lights: the path
//! tracer's estimates converge to the same radiance (the difference of the means within a
//! bound from the samples' own variances), and the BVH's is the less noisy.

use penumbra::format::test_scene::{load_str, ParseOptions};
use penumbra::integrator::{Integrator, TraceContext};
use penumbra::math::Vec2;
use penumbra::sampling::{Pcg32, Sampler, SamplerKind};
use penumbra::Scene;

/// A floor and a wall lit by `n` small emissive triangles of random colours and
/// orientations (some facing away from everything), and one quad light.
fn many_lights(n: usize, settings: &str) -> String {
    let mut s = format!(
        "size 16 12\ncamera 0 3 9 0 0 0 0 1 0 50\nintegrator pathtracer\n{settings}\n\
         diffuse 0.7 0.7 0.7\nvertex -8 0 -8\nvertex 8 0 -8\nvertex 8 0 8\nvertex -8 0 8\n\
         tri 0 2 1\ntri 0 3 2\nvertex -8 0 -3\nvertex 8 0 -3\nvertex 8 6 -3\nvertex -8 6 -3\n\
         tri 4 5 6\ntri 4 6 7\ndiffuse 0 0 0\n\
         quadLight -1 5 -1 0 0 0.5 0.5 0 0 2 2 2\n"
    );
    let mut rng = Pcg32::new(9, 3);
    let mut next = || rng.next_f32();
    for k in 0..n {
        let c = [next() * 14.0 - 7.0, 0.1 + next() * 3.0, next() * 9.0 - 3.0];
        let size = 0.05 + next() * 0.15;
        let e = [next() * 2.0 - 1.0, next() * 2.0 - 1.0, next() * 2.0 - 1.0];
        let f = [next() * 2.0 - 1.0, next() * 2.0 - 1.0, next() * 2.0 - 1.0];
        let colour = [next() * 8.0, next() * 8.0, next() * 8.0];
        s.push_str(&format!(
            "emission {} {} {}\nvertex {} {} {}\nvertex {} {} {}\nvertex {} {} {}\ntri {} {} {}\n",
            colour[0],
            colour[1],
            colour[2],
            c[0],
            c[1],
            c[2],
            c[0] + e[0] * size,
            c[1] + e[1] * size,
            c[2] + e[2] * size,
            c[0] + f[0] * size,
            c[1] + f[1] * size,
            c[2] + f[2] * size,
            8 + 3 * k,
            9 + 3 * k,
            10 + 3 * k,
        ));
    }
    s
}

/// Per pixel of `pixels`, the mean and variance of `n` independent samples of the
/// luminance of the radiance through its centre, under `seed`.
fn pixel_statistics(scene: &Scene, pixels: &[(u32, u32)], n: u32, seed: u64) -> Vec<(f64, f64)> {
    let integrator = Integrator::for_scene(scene).unwrap();
    let mut ctx = TraceContext::new(scene);
    let w = scene.settings.width;
    pixels
        .iter()
        .map(|&(x, y)| {
            let ray = scene
                .camera
                .ray(x as f32 + 0.5, y as f32 + 0.5, Vec2::splat(0.5));
            let (mut sum, mut sum2) = (0.0f64, 0.0f64);
            for i in 0..n {
                ctx.sampler = Sampler::new(SamplerKind::Stratified, (y * w + x) as u64, i, seed);
                let l = integrator.radiance(scene, &ray, &mut ctx);
                let v = (0.2126 * l.x + 0.7152 * l.y + 0.0722 * l.z) as f64;
                sum += v;
                sum2 += v * v;
            }
            let mean = sum / n as f64;
            (
                mean,
                (sum2 / n as f64 - mean * mean) * n as f64 / (n - 1) as f64,
            )
        })
        .collect()
}

#[test]
fn bvh_light_selection_converges_to_the_power_selections_radiance() {
    let pixels = [(2, 9), (8, 10), (13, 8), (5, 6), (8, 3), (11, 4)];
    let n = 6000;
    for settings in [
        "nexteventestimation mis\nimportancesampling brdf\nmaxdepth 2",
        "nexteventestimation on\nimportancesampling cosine\nmaxdepth 1",
    ] {
        let load = |selection: &str| {
            load_str(
                "many.test",
                &many_lights(400, &format!("{settings}\nlightselection {selection}")),
                ParseOptions { strict: true },
            )
            .unwrap()
            .scene
        };
        let (power, bvh) = (load("power"), load("bvh"));
        assert_eq!(power.emitters.len(), 401);
        let p = pixel_statistics(&power, &pixels, n, 1);
        let b = pixel_statistics(&bvh, &pixels, n, 2);
        let (mut var_power, mut var_bvh) = (0.0, 0.0);
        for (k, (&(mp, vp), &(mb, vb))) in p.iter().zip(&b).enumerate() {
            assert!(
                mp > 0.0 && vp > 0.0 && vb > 0.0,
                "pixel {k} is lit, by sampled light"
            );
            // The two means are independent estimates of one value: their difference over
            // its standard error is about normal; 4.5 is exceeded with probability 7e-6.
            let se = ((vp + vb) / n as f64).sqrt();
            let z = (mp - mb) / se;
            assert!(
                z.abs() < 4.5,
                "{settings}: pixel {k}: power {mp} bvh {mb} (z = {z:.2})"
            );
            var_power += vp;
            var_bvh += vb;
        }
        // The point of the tree: less noise for the same samples.
        assert!(
            var_bvh < 0.5 * var_power,
            "{settings}: variance bvh {var_bvh} vs power {var_power}"
        );
    }
}

#[test]
fn power_selection_renders_the_image_it_rendered_before_the_tree() {
    // scenes/many_lights.test under `lightselection power` at 2 spp, seed 0: FNV-1a of its
    // pixels' f32 bytes (row by row, RGB), as the build before the light BVH (af91173, which
    // ignores `lightselection`) wrote them to EXR. Images are the same on every host and
    // SIMD level (bench/same_images.sh checks the course scenes the same way).
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/many_lights.test");
    let scene = penumbra::format::test_scene::load_with(&path, ParseOptions::default(), |s| {
        s.light_selection = penumbra::scene::LightSelection::Power;
    })
    .unwrap()
    .scene;
    let options = penumbra::RenderOptions {
        spp: Some(2),
        ..Default::default()
    };
    let image = penumbra::render(&scene, &options, &|_, _| {}, None)
        .unwrap()
        .0;
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for y in 0..scene.settings.height {
        for x in 0..scene.settings.width {
            let c = image.get(x, y);
            for v in [c.x, c.y, c.z] {
                for b in v.to_le_bytes() {
                    hash = (hash ^ b as u64).wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
    }
    assert_eq!(hash, 0x0e6b_62c5_5ae3_32a8, "{hash:#x}");
}
