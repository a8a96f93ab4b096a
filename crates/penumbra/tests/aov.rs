//! AOVs against closed forms on analytic scenes (depth and normal of a sphere and of a quad,
//! albedo seen in a mirror and through a pane, ids), against brute force (the variance), and
//! as deterministic as the beauty (threads, tiles, checkpoints).

use penumbra::aov::{Aov, AovImage, AovSet, PlaneData};
use penumbra::format::test_scene::{load_str, ParseOptions};
use penumbra::integrator::Integrator;
use penumbra::math::Vec3;
use penumbra::render::{
    render_aovs, render_tile, Checkpoint, Progressive, ProgressiveOptions, RenderOptions, Tile,
};
use penumbra::Scene;

const W: u32 = 24;
const H: u32 = 18;
const FOVY_DEG: f32 = 40.0;

fn scene(body: &str) -> Scene {
    let text = format!(
        "size {W} {H}\ncamera 0 0 4 0 0 0 0 1 0 {FOVY_DEG}\nintegrator pathtracer\nspp 1\n\
         maxdepth 2\n{body}"
    );
    load_str("aov.test", &text, ParseOptions { strict: true })
        .unwrap()
        .scene
}

fn aovs(scene: &Scene, names: &str, spp: u32, threads: usize, tile: u32) -> AovImage {
    let options = RenderOptions {
        spp: Some(spp),
        threads: Some(threads),
        tile_size: tile,
        aovs: AovSet::parse(names).unwrap(),
        ..Default::default()
    };
    render_aovs(scene, &options, &|_, _| {}, None).unwrap().0
}

/// The camera ray through the centre of pixel (x, y), by the look-at frame's definition
/// (eye at z = 4 looking down -z, y up): origin and unit direction.
fn centre_ray(x: u32, y: u32) -> (Vec3, Vec3) {
    let t = (FOVY_DEG.to_radians() / 2.0).tan();
    let aspect = W as f32 / H as f32;
    let sx = (2.0 * (x as f32 + 0.5) / W as f32 - 1.0) * t * aspect;
    let sy = (1.0 - 2.0 * (y as f32 + 0.5) / H as f32) * t;
    (
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::new(sx, sy, -1.0).normalize(),
    )
}

fn at(values: &[f32], k: usize, x: u32, y: u32) -> &[f32] {
    let i = (y * W + x) as usize * k;
    &values[i..i + k]
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn depth_normal_and_position_of_a_sphere_are_its_closed_forms() {
    let r = 1.2;
    let s = scene(&format!("diffuse 0.5 0.5 0.5\nsphere 0 0 0 {r}\n"));
    let img = aovs(&s, "normal,depth,position", 1, 2, 8);
    let (depth, normal, position) = (
        img.floats(Aov::Depth).unwrap(),
        img.floats(Aov::Normal).unwrap(),
        img.floats(Aov::Position).unwrap(),
    );
    let (mut hits, mut misses) = (0, 0);
    for y in 0..H {
        for x in 0..W {
            let (o, d) = centre_ray(x, y);
            // |o + t d|^2 = r^2 with |d| = 1: t = -b - sqrt(b^2 - c).
            let (b, c) = (o.dot(d), o.dot(o) - r * r);
            let disc = b * b - c;
            let got = at(depth, 1, x, y)[0];
            if disc < 1e-3 {
                if disc < -1e-3 {
                    assert_eq!(got, f32::INFINITY, "miss at ({x}, {y})");
                    assert_eq!(at(normal, 3, x, y), [0.0; 3]);
                    assert_eq!(at(position, 3, x, y), [0.0; 3]);
                    misses += 1;
                }
                continue;
            }
            let t = -b - disc.sqrt();
            let p = o + d * t;
            assert!(close(got, t, 1e-4), "depth {got} vs {t} at ({x}, {y})");
            for k in 0..3 {
                assert!(
                    close(at(normal, 3, x, y)[k], p[k] / r, 1e-3),
                    "normal at ({x}, {y})"
                );
                assert!(
                    close(at(position, 3, x, y)[k], p[k], 1e-3),
                    "position at ({x}, {y})"
                );
            }
            hits += 1;
        }
    }
    assert!(hits > 50 && misses > 50, "{hits} hits, {misses} misses");
}

/// A quad in the plane z = `z` facing the camera, of the current material.
fn quad(z: f32, half: f32) -> String {
    format!(
        "vertex {a} {a} {z}\nvertex {b} {a} {z}\nvertex {b} {b} {z}\nvertex {a} {b} {z}\n\
         tri 0 1 2\ntri 0 2 3\n",
        a = -half,
        b = half
    )
}

#[test]
fn depth_of_a_quad_is_the_distance_to_its_plane_along_the_ray() {
    let z = -1.5;
    let s = scene(&format!(
        "maxverts 4\ndiffuse 0.3 0.6 0.9\n{}",
        quad(z, 10.0)
    ));
    let img = aovs(&s, "depth,normal,albedo", 1, 1, 16);
    for y in 0..H {
        for x in 0..W {
            let (o, d) = centre_ray(x, y);
            let t = (z - o.z) / d.z;
            let got = at(img.floats(Aov::Depth).unwrap(), 1, x, y)[0];
            assert!(close(got, t, 1e-5), "{got} vs {t}");
            assert_eq!(
                at(img.floats(Aov::Normal).unwrap(), 3, x, y),
                [0.0, 0.0, 1.0]
            );
            assert_eq!(
                at(img.floats(Aov::Albedo).unwrap(), 3, x, y),
                [0.3, 0.6, 0.9]
            );
        }
    }
}

#[test]
fn albedo_seen_in_a_mirror_and_through_a_pane_is_the_surface_behind() {
    // A smooth metal mirror in the plane y = z (facing the camera and down), and a floor at
    // y = -3 (wound to face down too): the camera sees the floor in the mirror.
    let wall = [0.2, 0.5, 0.7];
    let body = format!(
        "maxverts 8\nbrdf pbr\nmetallic 1\nroughness 0\ndiffuse 1 1 1\n\
         vertex -9 -9 -9\nvertex 9 -9 -9\nvertex 9 9 9\nvertex -9 9 9\ntri 0 1 2\ntri 0 2 3\n\
         brdf phong\nmetallic 0\nroughness 1\ndiffuse {} {} {}\n\
         vertex -50 -3 -50\nvertex 50 -3 -50\nvertex 50 -3 50\nvertex -50 -3 50\n\
         tri 4 5 6\ntri 4 6 7\n",
        wall[0], wall[1], wall[2]
    );
    let s = scene(&body);
    let img = aovs(&s, "albedo,normal,depth", 1, 2, 8);
    let (cx, cy) = (W / 2, H / 2);
    assert_eq!(at(img.floats(Aov::Albedo).unwrap(), 3, cx, cy), wall);
    // The normal is the floor's as wound (through the mirror), the depth the mirror's.
    let n = at(img.floats(Aov::Normal).unwrap(), 3, cx, cy);
    assert!(close(n[1], -1.0, 1e-6) && n[0].abs() < 1e-6, "{n:?}");
    let (o, d) = centre_ray(cx, cy);
    // The mirror's plane: y = z.
    let t = (o.y - o.z) / (d.z - d.y);
    assert!(close(
        at(img.floats(Aov::Depth).unwrap(), 1, cx, cy)[0],
        t,
        1e-5
    ));

    // A thin pane (index 1) tinted 0.5 in front of a wall: the wall's albedo times the tint.
    let body = format!(
        "maxverts 8\ntransmission 0.5 0.25 1\nior 1\n{}diffuse {} {} {}\ntransmission 0 0 0\n\
         ior 1.5\nvertex -9 -9 -2\nvertex 9 -9 -2\nvertex 9 9 -2\nvertex -9 9 -2\n\
         tri 4 5 6\ntri 4 6 7\n",
        quad(1.0, 9.0),
        wall[0],
        wall[1],
        wall[2]
    );
    let img = aovs(&scene(&body), "albedo", 1, 1, 16);
    let a = at(img.floats(Aov::Albedo).unwrap(), 3, cx, cy);
    assert_eq!(a, [wall[0] * 0.5, wall[1] * 0.25, wall[2]]);
}

#[test]
fn ids_name_the_object_and_material_of_the_first_sample_and_misses_are_max() {
    let s =
        scene("diffuse 0.9 0.1 0.1\nsphere -1 0 0 0.6\ndiffuse 0.1 0.9 0.1\nsphere 1 0 0 0.6\n");
    let img = aovs(&s, "object,material,primitive", 4, 2, 8);
    let ids = |aov| match &img.plane(aov).unwrap().data {
        PlaneData::U32(d) => d.clone(),
        PlaneData::F32(_) => panic!("ids are integers"),
    };
    let (objects, materials, prims) = (ids(Aov::Object), ids(Aov::Material), ids(Aov::Primitive));
    let left = ((H / 2) * W + W / 2 - W / 4) as usize;
    let right = ((H / 2) * W + W / 2 + W / 4) as usize;
    assert_ne!(objects[left], objects[right]);
    assert_eq!(
        s.materials[materials[left] as usize].diffuse,
        Vec3::new(0.9, 0.1, 0.1)
    );
    assert_eq!(
        s.materials[materials[right] as usize].diffuse,
        Vec3::new(0.1, 0.9, 0.1)
    );
    assert_eq!(prims[left], 0, "a sphere is one primitive");
    for corner in [0, (W * H - 1) as usize] {
        assert_eq!(
            [objects[corner], materials[corner], prims[corner]],
            [u32::MAX; 3]
        );
    }
}

fn lit_scene() -> Scene {
    scene(
        "nexteventestimation mis\ndiffuse 0.7 0.6 0.5\nsphere 0 0 0 1\n\
         transmission 0.9 0.9 0.9\nsphere 1.1 0.6 1 0.4\ntransmission 0 0 0\n\
         diffuse 0 0 0\nemission 5 5 5\nsphere 1 2 1 0.5\n",
    )
}

#[test]
fn variance_is_that_of_the_samples_one_by_one() {
    let s = lit_scene();
    let spp = 20;
    let img = aovs(&s, "variance,samples", spp, 2, 8);
    // Brute force: each sample alone, as a tile of the whole image, then the textbook
    // formula s^2 / N with s^2 the unbiased sample variance.
    let integrator = Integrator::for_scene(&s).unwrap();
    let tile = Tile {
        x0: 0,
        y0: 0,
        x1: W,
        y1: H,
    };
    let per_sample: Vec<Vec<[f64; 3]>> = (0..spp)
        .map(|i| render_tile(&s, &integrator, tile, i..i + 1, spp, 0, AovSet::NONE, None).sums)
        .collect();
    let variance = img.floats(Aov::Variance).unwrap();
    let mut nonzero = 0;
    for p in 0..(W * H) as usize {
        for c in 0..3 {
            let xs: Vec<f64> = per_sample.iter().map(|s| s[p][c]).collect();
            let n = xs.len() as f64;
            let mean = xs.iter().sum::<f64>() / n;
            let s2 = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
            let want = s2 / n;
            let got = variance[p * 3 + c] as f64;
            assert!((got - want).abs() <= 1e-5 * (1.0 + want), "{got} vs {want}");
            nonzero += (want > 1e-6) as usize;
        }
    }
    assert!(nonzero > 100, "the scene is noisy: {nonzero}");
    match &img.plane(Aov::Samples).unwrap().data {
        PlaneData::U32(n) => assert!(n.iter().all(|&n| n == spp)),
        PlaneData::F32(_) => panic!("a count"),
    }
}

fn bits(img: &AovImage) -> Vec<u32> {
    let mut out: Vec<u32> = img
        .beauty
        .pixels
        .iter()
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect();
    for p in &img.planes {
        match &p.data {
            PlaneData::F32(d) => out.extend(d.iter().map(|v| v.to_bits())),
            PlaneData::U32(d) => out.extend(d),
        }
    }
    out
}

const ALL: &str = "albedo,normal,depth,position,object,material,primitive,samples,variance";

#[test]
fn aovs_are_the_same_bits_for_any_threads_tiles_and_checkpoint_split() {
    let s = lit_scene();
    let spp = 40;
    let want = aovs(&s, ALL, spp, 1, 16);
    // The beauty is the one rendered without AOVs.
    let plain = penumbra::render(
        &s,
        &RenderOptions {
            spp: Some(spp),
            ..Default::default()
        },
        &|_, _| {},
        None,
    )
    .unwrap()
    .0;
    assert_eq!(want.beauty, plain);
    for (threads, tile) in [(2, 16), (3, 5), (2, 64)] {
        assert!(bits(&aovs(&s, ALL, spp, threads, tile)) == bits(&want));
    }
    // Stopped after the first pass, through a checkpoint's bytes, resumed with other tiles.
    let options = RenderOptions {
        spp: Some(spp),
        threads: Some(2),
        tile_size: 7,
        aovs: AovSet::parse(ALL).unwrap(),
        ..Default::default()
    };
    let mut p = Progressive::new(&s, &options).unwrap();
    let limits = ProgressiveOptions {
        time_limit: Some(std::time::Duration::ZERO),
        ..Default::default()
    };
    p.run(&limits, &|_, _| {}, None).unwrap();
    assert_eq!(p.samples_done(), 16);
    let c = Checkpoint::from_bytes("c", &p.checkpoint().to_bytes()).unwrap();
    let resumed = RenderOptions {
        tile_size: 3,
        threads: Some(1),
        ..options.clone()
    };
    let mut r = Progressive::resume(&s, &resumed, c.clone(), "c").unwrap();
    r.run(&ProgressiveOptions::default(), &|_, _| {}, None)
        .unwrap();
    assert!(bits(&r.aov_image()) == bits(&want));
    // A checkpoint with other AOVs is refused, saying which.
    let other = RenderOptions {
        aovs: AovSet::parse("albedo").unwrap(),
        ..options
    };
    let e = Progressive::resume(&s, &other, c, "c.ckpt")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("c.ckpt") && e.contains("(this render: albedo)"),
        "{e}"
    );
}
