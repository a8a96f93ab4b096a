//! The Khronos sample models, each checked for what it is made to show
//! (`../shared/models/gltf/README.md`), by probing the built scene with rays: the colour a
//! ray finds is the textured base colour at its hit, so the checks are exact and free of
//! noise. Skipped, loudly, where the shared models are absent.

use super::{parse_file, CameraChoice, GltfOptions};
use crate::math::{Ray, Vec3};
use crate::scene::Scene;
use crate::texture::srgb_to_linear;
use std::path::PathBuf;

fn model(rel: &str) -> Option<PathBuf> {
    crate::test_support::shared_path(env!("CARGO_MANIFEST_DIR"), &format!("models/gltf/{rel}"))
}

fn scene(path: &std::path::Path, options: &GltfOptions) -> Scene {
    parse_file(path, options).unwrap().builder.build().unwrap()
}

/// The base colour that a ray from the camera's eye toward `p` finds, and the hit's distance
/// from `p` along it (0 where the ray stops at `p`); `None` if it hits nothing.
fn probe(scene: &Scene, p: Vec3) -> Option<(Vec3, f32)> {
    let eye = scene.camera.eye();
    cast(scene, Ray::new(eye, (p - eye).normalize())).map(|(c, t)| (c, t - (p - eye).length()))
}

/// The base colour and distance of `ray`'s nearest hit.
fn cast(scene: &Scene, ray: Ray) -> Option<(Vec3, f32)> {
    let hit = scene.intersect(&ray)?;
    let material = scene.hit_material(&hit);
    Some((scene.diffuse_at(&ray, &hit, material, 0.0), hit.t))
}

fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
    (a - b).abs().max_element() <= tolerance
}

#[test]
fn texture_coordinate_quadrants_show_the_image_quadrants_upright() {
    let Some(path) = model("TextureCoordinateTest/glTF/TextureCoordinateTest.gltf") else {
        return;
    };
    let scene = scene(&path, &GltfOptions::default());
    // The template decoded on its own: texel (i, j) from the top-left, sRGB to linear.
    let image = image::open(path.with_file_name("TextureCoordinateTemplate.png"))
        .unwrap()
        .to_rgb8();
    let (w, h) = (image.width() as f32, image.height() as f32);
    // Each quad: its world top-left corner, the glTF uv there (origin top-left, v down) and
    // its factor; 1 world unit spans 0.4 in uv, v growing downward in the world.
    let quads = [
        ((-1.2, 1.2), (0.0, 0.0), Vec3::new(0.8, 0.8, 0.0)),
        ((0.2, 1.2), (0.6, 0.0), Vec3::new(0.8, 0.08, 0.0)),
        ((-1.2, -0.2), (0.0, 0.6), Vec3::new(0.0, 0.16, 0.8)),
        ((0.2, -0.2), (0.6, 0.6), Vec3::new(0.0, 0.8, 0.0)),
    ];
    let texel = |x: u32, y: u32| {
        Vec3::from(
            image
                .get_pixel(x, y)
                .0
                .map(|c| srgb_to_linear(c as f64 / 255.0) as f32),
        )
    };
    // Texels that tell the orientation (the labels' letters): unlike the texels mirrored
    // across the image's middle, where a flipped v or u would read. Probed at their centres,
    // where bilinear filtering returns the texel itself.
    let telling = |x: u32, y: u32| {
        let c = texel(x, y);
        let (mx, my) = (image.width() - 1 - x, image.height() - 1 - y);
        !close(texel(x, my), c, 0.1) && !close(texel(mx, y), c, 0.1)
    };
    for ((x0, y0), (u0, v0), factor) in quads {
        let mut checked = 0;
        for k in 0..10000 {
            let (tx, ty) = (
                ((u0 + 0.02 + 0.36 * (k % 100) as f32 / 100.0) * w) as u32,
                ((v0 + 0.02 + 0.36 * (k / 100) as f32 / 100.0) * h) as u32,
            );
            if !telling(tx, ty) {
                continue;
            }
            let (u, v) = ((tx as f32 + 0.5) / w, (ty as f32 + 0.5) / h);
            let p = Vec3::new(x0 + (u - u0) / 0.4, y0 - (v - v0) / 0.4, 0.0);
            let want = texel(tx, ty) * factor;
            let (got, _) = probe(&scene, p).expect("the quad is in view");
            assert!(
                close(got, want, 2e-3),
                "quad at ({x0}, {y0}) uv ({u}, {v}): {got} != {want}"
            );
            checked += 1;
        }
        assert!(
            checked >= 10,
            "quad at ({x0}, {y0}): {checked} telling texels"
        );
    }
}

#[test]
fn texture_settings_test_column_matches_the_sample_pass_column() {
    let Some(path) = model("TextureSettingsTest/glTF/TextureSettingsTest.gltf") else {
        return;
    };
    let scene = scene(&path, &GltfOptions::default());
    // Each row's mesh spans x 0.005 to 3.051 and 0.9 in height: the test box at its left,
    // the sample box 2.146 to its right. The root node turns local +z to world +y.
    let rows = [
        ("mirror t", -5.164845),
        ("mirror s", -4.127845),
        ("repeat t", -3.090845),
        ("repeat s", -2.053845),
        ("clamp t", -1.019632),
        ("clamp s", 0.017368),
        ("double-sided", 1.070258),
        ("single-sided", 2.094691),
    ];
    let offset = 3.050771 - 0.9;
    let mut report = Vec::new();
    for (name, z0) in rows {
        let (mut same, mut total) = (0, 0);
        for i in 0..12 {
            for j in 0..12 {
                let x = 0.005 + 0.05 + 0.8 * (i as f32 + 0.5) / 12.0;
                let y = z0 + 0.05 + 0.8 * (j as f32 + 0.5) / 12.0;
                let test = probe(&scene, Vec3::new(x, y, 0.0)).unwrap().0;
                let sample = probe(&scene, Vec3::new(x + offset, y, 0.0)).unwrap().0;
                same += close(test, sample, 0.05) as u32;
                total += 1;
            }
        }
        report.push((name, same, total));
    }
    // Bilinear edges differ where the boxes' texels fall differently (126 of 144 at least);
    // a wrong wrap mode or culling agrees at 88 or fewer.
    assert!(
        report
            .iter()
            .all(|&(_, same, total)| same * 100 >= total * 80),
        "probes that agree, by row: {report:?}"
    );
}

#[test]
fn orientation_test_arrows_point_at_their_targets() {
    let Some(path) = model("OrientationTest/glTF/OrientationTest.gltf") else {
        return;
    };
    let scene = scene(&path, &GltfOptions::default());
    // (arrow node translation, target bounds from the file, colour). Each arrow runs 3
    // units from its node's origin; a ray from the target's centre toward that origin meets
    // the arrow's tip first if, and only if, the node's rotation points the arrow there.
    let arrows = [
        (
            [5.0, 0.0, 0.0],
            [4.669, 2.460, -2.553],
            [5.331, 3.433, -1.723],
            [0.8, 0.0, 0.0],
        ),
        (
            [-5.0, 0.0, 0.0],
            [-5.331, 2.991, -0.012],
            [-4.669, 4.039, 0.700],
            [0.0, 0.8, 0.8],
        ),
        (
            [0.0, 5.0, 0.0],
            [2.822, 4.669, -1.683],
            [3.864, 5.331, -1.011],
            [0.0, 0.8, 0.0],
        ),
        (
            [0.0, -5.0, 0.0],
            [-1.169, -5.331, 2.937],
            [-0.469, -4.669, 3.992],
            [0.8, 0.0, 0.8],
        ),
        (
            [0.0, 0.0, 5.0],
            [-1.365, 2.901, 4.669],
            [-0.674, 3.953, 5.331],
            [0.0, 0.0, 0.8],
        ),
        (
            [0.0, 0.0, -5.0],
            [0.810, 2.872, -5.331],
            [1.494, 3.921, -4.669],
            [0.8, 0.8, 0.0],
        ),
    ];
    for (origin, lo, hi, colour) in arrows {
        let (origin, colour) = (Vec3::from(origin), Vec3::from(colour));
        let target = 0.5 * (Vec3::from(lo) + Vec3::from(hi));
        let to_origin = origin - target;
        let tip = to_origin.length() - 3.0;
        let mut ray = Ray::new(target, to_origin.normalize());
        // Past the target's own ring.
        ray.t_min = 0.4;
        let (got, t) = cast(&scene, ray).expect("the arrow or the cube");
        assert!(
            close(got, colour, 1e-4) && (t - tip).abs() < 0.25,
            "arrow at {origin}: the ray from its target found {got} at {t} (tip at {tip})"
        );
    }
}

#[test]
fn cameras_frame_their_views_and_are_chosen_by_index() {
    let Some(path) = model("Cameras/glTF/Cameras.gltf") else {
        return;
    };
    // Perspective: yfov 0.7, aspect 1 (640 x 640).
    let perspective = scene(&path, &GltfOptions::default());
    assert_eq!(
        (perspective.settings.width, perspective.settings.height),
        (640, 640)
    );
    let centre = perspective
        .camera
        .ray(320.0, 320.0, crate::math::Vec2::ZERO);
    let top = perspective.camera.ray(320.0, 0.0, crate::math::Vec2::ZERO);
    let half = centre.dir.normalize().angle_between(top.dir.normalize());
    assert!(
        (half - 0.35).abs() < 1e-4,
        "half the vertical field of view: {half}"
    );
    let by_index = GltfOptions {
        camera: Some(CameraChoice::Index(1)),
        ..GltfOptions::default()
    };
    let e = parse_file(
        &path,
        &GltfOptions {
            camera: Some(CameraChoice::Index(2)),
            ..GltfOptions::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("--camera 2") && e.contains("0, 1"), "{e}");
    let e = parse_file(
        &path,
        &GltfOptions {
            camera: Some(CameraChoice::Name("nowhere".into())),
            ..GltfOptions::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("nowhere"), "{e}");
    // Orthographic: xmag = ymag = 1, so a 640 x 640 image 2 units on a side; parallel rays
    // whose origins at the image's edges lie 1 unit either side of the centre's.
    let orthographic = scene(&path, &by_index);
    assert_eq!(
        (orthographic.settings.width, orthographic.settings.height),
        (640, 640)
    );
    let centre = orthographic
        .camera
        .ray(320.0, 320.0, crate::math::Vec2::ZERO);
    for (x, y) in [(0.0, 320.0), (640.0, 320.0), (320.0, 0.0), (320.0, 640.0)] {
        let edge = orthographic.camera.ray(x, y, crate::math::Vec2::ZERO);
        assert!((edge.dir - centre.dir).length() < 1e-6);
        let d = (edge.origin - centre.origin).length();
        assert!(
            (d - 1.0).abs() < 1e-5,
            "edge ({x}, {y}) at {d} from the centre"
        );
    }
}

#[test]
fn alpha_modes_cut_blend_or_ignore_the_texture_alpha() {
    let Some(path) = model("AlphaBlendModeTest/glTF-Binary/AlphaBlendModeTest.glb") else {
        return;
    };
    let scene = scene(&path, &GltfOptions::default());
    // The panels' texture (images[3], a PNG in the binary chunk), decoded on its own.
    let glb = gltf::Gltf::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let view = match glb.images().nth(3).unwrap().source() {
        gltf::image::Source::View { view, .. } => view,
        _ => panic!("the sample embeds its images"),
    };
    let blob = glb.blob.as_ref().unwrap();
    let png = &blob[view.offset()..view.offset() + view.length()];
    let image = image::load_from_memory(png).unwrap().to_rgba8();
    let (w, h) = (image.width() as f32, image.height() as f32);
    // Each panel spans x -0.55..0.55 and y 0.1..1.97 about its node, uv u 0.125..0.675
    // left to right and v 0.05..0.985 top to bottom (glTF's v runs down the image).
    let alpha_at = |x: f32, y: f32| {
        let u = 0.125 + (x + 0.55) / 1.1 * 0.55;
        let v = 0.05 + (1.97 - y) / 1.87 * 0.935;
        let (i, j) = ((u * w) as u32, (v * h) as u32);
        // Away from edges only: bilinear filtering blends neighbours.
        let around = [
            (0, 0),
            (1, 0),
            (0, 1),
            (1, 1),
            (-1, 0),
            (0, -1),
            (-1, -1),
            (1, -1),
            (-1, 1),
        ];
        let a: Vec<f32> = around
            .iter()
            .map(|&(di, dj)| {
                let (x, y) = ((i as i32 + di) as u32, (j as i32 + dj) as u32);
                image
                    .get_pixel(x.min(image.width() - 1), y.min(image.height() - 1))
                    .0[3] as f32
                    / 255.0
            })
            .collect();
        let (lo, hi) = a
            .iter()
            .fold((1f32, 0f32), |(l, u), &x| (l.min(x), u.max(x)));
        (hi - lo < 0.02).then_some(a[0])
    };
    // (node x, mode): None opaque, Some(cutoff) a mask, Some(-1) blend.
    for (x0, cutoff) in [
        (-3.0, None),
        (-1.5, Some(-1.0)),
        (0.0, Some(0.25)),
        (1.5, Some(0.5)),
        (3.0, Some(0.75)),
    ] {
        let (mut passed, mut expected, mut n, mut contradictions) = (0.0, 0.0, 0.0, 0);
        let mut crossed_cutoff = [0; 2];
        for i in 0..60 {
            for j in 0..100 {
                let (x, y) = (
                    -0.5 + 1.0 * (i as f32 + 0.5) / 60.0,
                    0.15 + 1.77 * (j as f32 + 0.5) / 100.0,
                );
                let Some(alpha) = alpha_at(x, y) else {
                    continue;
                };
                let through = match probe(&scene, Vec3::new(x0 + x, y, 0.0)) {
                    Some((_, t)) => t > 1e-2,
                    None => true,
                };
                n += 1.0;
                passed += through as u32 as f32;
                expected += 1.0 - alpha;
                match cutoff {
                    None => contradictions += through as u32,
                    Some(c) if c >= 0.0 => {
                        if (alpha - c).abs() > 0.02 {
                            contradictions += (through != (alpha < c)) as u32;
                            crossed_cutoff[(alpha < c) as usize] += 1;
                        }
                    }
                    Some(_) => {}
                }
            }
        }
        assert!(n > 1000.0, "panel at {x0}: {n} probes away from edges");
        assert_eq!(contradictions, 0, "panel at {x0}");
        if let Some(c) = cutoff.filter(|&c| c >= 0.0) {
            // The texture's alpha ramp lies on both sides of every cutoff.
            assert!(
                crossed_cutoff.iter().all(|&k| k > 50),
                "cutoff {c}: {crossed_cutoff:?}"
            );
        }
        if cutoff == Some(-1.0) {
            // Stochastic: the fraction let through is the mean transparency, within 4
            // binomial standard deviations.
            let (p, q) = (passed / n, expected / n);
            let sigma = (q * (1.0 - q) / n).sqrt();
            assert!(
                (p - q).abs() < 4.0 * sigma + 1e-3,
                "blend: {p} through, {q} expected"
            );
            assert!(
                q > 0.1 && q < 0.9,
                "the blend panel's alpha is partial: {q}"
            );
        }
    }
}

#[test]
fn a_test_scene_places_a_gltf_file_under_its_transform() {
    let Some(path) = model("Box/glTF-Binary/Box.glb") else {
        return;
    };
    let text = format!(
        "size 20 20\ncamera 10 0 8 10 0 0 0 1 0 45\npushTransform\ntranslate 10 0 0\nscale 2 2 2\n\
         gltf {}\npopTransform\n",
        path.display()
    );
    let loaded = crate::format::test_scene::load_str(
        "box.test",
        &text,
        crate::format::test_scene::ParseOptions { strict: true },
    )
    .unwrap();
    // Box.glb is the unit cube about the origin (under its own node transform).
    let b = loaded.scene.bounds();
    assert!(
        (b.min - Vec3::new(9.0, -1.0, -1.0)).abs().max_element() < 1e-4,
        "{b:?}"
    );
    assert!(
        (b.max - Vec3::new(11.0, 1.0, 1.0)).abs().max_element() < 1e-4,
        "{b:?}"
    );
    let (colour, t) = probe(&loaded.scene, Vec3::new(10.0, 0.0, 1.0)).unwrap();
    assert!(t.abs() < 1e-3, "the front face at z = 1: {t}");
    // Box's material: base colour (0.8, 0, 0).
    assert!(close(colour, Vec3::new(0.8, 0.0, 0.0), 1e-6), "{colour}");
    let e = crate::format::test_scene::load_str(
        "box.test",
        "size 2 2\ncamera 0 0 1 0 0 0 0 1 0 45\ngltf /nonexistent/x.glb\n",
        crate::format::test_scene::ParseOptions { strict: true },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("box.test:3") && e.contains("x.glb"), "{e}");
}

#[test]
fn the_text_form_of_a_gltf_scene_renders_the_same_image() {
    for (rel, camera) in [
        (
            "TextureCoordinateTest/glTF/TextureCoordinateTest.gltf",
            None,
        ),
        ("Cameras/glTF/Cameras.gltf", Some(CameraChoice::Index(1))),
    ] {
        let Some(path) = model(rel) else {
            return;
        };
        let options = GltfOptions {
            camera,
            ..GltfOptions::default()
        };
        let (parsed, text) = super::parse_with_text(&path, &options).unwrap();
        let direct = parsed.builder.build().unwrap();
        let from_text = crate::format::test_scene::load_str(
            &path.display().to_string(),
            &text,
            crate::format::test_scene::ParseOptions { strict: true },
        )
        .unwrap()
        .scene;
        assert_eq!(direct.settings, from_text.settings, "{text}");
        assert_eq!(
            direct.environment.is_some(),
            from_text.environment.is_some()
        );
        // The same camera rays, finding the same surfaces and colours.
        let (w, h) = (direct.settings.width as f32, direct.settings.height as f32);
        for k in 0..64 {
            let (x, y) = (
                (k % 8) as f32 / 8.0 * w + 3.5,
                (k / 8) as f32 / 8.0 * h + 2.25,
            );
            let a = direct.camera.ray(x, y, crate::math::Vec2::ZERO);
            let b = from_text.camera.ray(x, y, crate::math::Vec2::ZERO);
            assert_eq!((a.origin, a.dir), (b.origin, b.dir), "{rel}\n{text}");
            assert_eq!(cast(&direct, a), cast(&from_text, b), "{rel} ({x}, {y})");
        }
    }
}

/// The shading normal, bent by the normal map, where a ray straight down -Z at (x, y) hits.
fn mapped_normal(scene: &Scene, x: f32, y: f32) -> Vec3 {
    let ray = Ray::new(Vec3::new(x, y, 5.0), -Vec3::Z);
    let hit = scene
        .intersect(&ray)
        .expect("a test cell is under the probe");
    let mut si = scene.surface(&ray, &hit);
    scene.shade(&ray, &hit, &mut si, 0.0);
    si.ns
}

/// In each of five rows (y = -0.8 to 0.8), every normal-mapped cell of a group (its centre
/// x among `mapped`) shows the normals of the real bump in the group's geometry cell
/// (centre x `geometry`), point for point over the bump (radius 0.1).
fn normal_maps_match_the_geometry(path: &std::path::Path, groups: &[(f32, &[f32])]) {
    let scene = scene(path, &GltfOptions::default());
    let mut worst = 1.0f32;
    for row in 0..5 {
        let y = -0.8 + 0.4 * row as f32;
        for &(geometry, mapped) in groups {
            for k in 0..49 {
                let (dx, dy) = (0.02 * (k % 7) as f32 - 0.06, 0.02 * (k / 7) as f32 - 0.06);
                if dx * dx + dy * dy > 0.07 * 0.07 {
                    continue;
                }
                let want = mapped_normal(&scene, geometry + dx, y + dy);
                for &x in mapped {
                    let got = mapped_normal(&scene, x + dx, y + dy);
                    worst = worst.min(got.dot(want));
                }
            }
        }
    }
    // A flipped green channel or a wrong tangent turns the lateral components (up to 0.7
    // here) around: cosines near 0 or below.
    assert!(worst > 0.97, "{}: worst cosine {worst}", path.display());
}

#[test]
fn normal_tangent_tests_show_the_bumps_geometry_with_derived_and_given_tangents() {
    // No TANGENT: tangents from the texture coordinates.
    if let Some(path) = model("NormalTangentTest/glTF-Binary/NormalTangentTest.glb") {
        normal_maps_match_the_geometry(
            &path,
            &[(-0.96, &[-0.64]), (-0.16, &[0.16]), (0.64, &[0.96])],
        );
    }
    // TANGENT given, with cells whose texture is mirrored in v and in u.
    if let Some(path) = model("NormalTangentMirrorTest/glTF-Binary/NormalTangentMirrorTest.glb") {
        normal_maps_match_the_geometry(
            &path,
            &[
                (-1.2746, &[-0.955, -0.629, -0.291]),
                (0.2999, &[0.62, 0.941, 1.264]),
            ],
        );
    }
}
