//! The GPU backend against independent truth on lavapipe (or any adapter): the furnace
//! test's closed form, the CPU renderer in expectation, and the CPU's `Scene::intersect`
//! ray by ray. Images are tiny so that the suite stays quick on CPU Vulkan.

mod support;

use penumbra::math::Vec3;
use penumbra::test_support::shared_path;
use penumbra_gpu::GpuError;
use support::*;

/// A closed cube of black emitters of radiance `le` (two triangles a face, wound so that
/// they emit inward) around a white diffuse unit sphere, seen from inside.
fn furnace(settings: &str, le: f32) -> String {
    let mut s = format!(
        "size 16 16\nintegrator pathtracer\nmaxdepth 3\ncamera 0 0 3 0 0 0 0 1 0 60\n{settings}\n\
         ambient 0 0 0\ndiffuse 0 0 0\nemission {le} {le} {le}\nmaxverts 8\n"
    );
    for z in [-5, 5] {
        for y in [-5, 5] {
            for x in [-5, 5] {
                s += &format!("vertex {x} {y} {z}\n");
            }
        }
    }
    // Faces as corner indices (bit 0 x, bit 1 y, bit 2 z) with the inward normal.
    let faces: [([usize; 4], [f32; 3]); 6] = [
        ([0, 2, 6, 4], [1.0, 0.0, 0.0]),
        ([1, 3, 7, 5], [-1.0, 0.0, 0.0]),
        ([0, 1, 5, 4], [0.0, 1.0, 0.0]),
        ([2, 3, 7, 6], [0.0, -1.0, 0.0]),
        ([0, 1, 3, 2], [0.0, 0.0, 1.0]),
        ([4, 5, 7, 6], [0.0, 0.0, -1.0]),
    ];
    let corner = |i: usize| {
        Vec3::new(
            if i & 1 == 0 { -5.0 } else { 5.0 },
            if i & 2 == 0 { -5.0 } else { 5.0 },
            if i & 4 == 0 { -5.0 } else { 5.0 },
        )
    };
    for (q, n) in faces {
        for [a, b, c] in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            let normal = (corner(b) - corner(a)).cross(corner(c) - corner(a));
            let (b, c) = if normal.dot(Vec3::from(n)) > 0.0 {
                (b, c)
            } else {
                (c, b)
            };
            s += &format!("tri {a} {b} {c}\n");
        }
    }
    s + "emission 0 0 0\ndiffuse 1 1 1\nsphere 0 0 0 1\n"
}

#[test]
fn a_white_sphere_in_a_uniform_emitter_has_the_emitters_radiance() {
    let Some(gpu) = gpu() else { return };
    let le = 0.5;
    for settings in [
        "nexteventestimation off\nimportancesampling cosine",
        "nexteventestimation off\nimportancesampling hemisphere",
        "nexteventestimation on\nimportancesampling cosine",
        "nexteventestimation mis\nimportancesampling brdf",
    ] {
        let scene = load_text("furnace", &furnace(settings, le), 16, 16);
        let image = render_gpu(&gpu, &scene, 64, 1);
        let values: Vec<f64> = image.pixels.iter().map(|p| p.x as f64).collect();
        let (mean, var) = mean_var(&values);
        let se = (var / values.len() as f64).sqrt();
        // Every pixel estimates le; the pixels are independent estimates of it.
        assert!(
            (mean - le as f64).abs() <= 5.0 * se + 1e-5,
            "{settings}: mean {mean} (standard error {se}), expected {le}"
        );
        if settings.contains("off\nimportancesampling cosine") {
            // f cos / pdf = 1 exactly: no noise at all.
            for p in &image.pixels {
                assert!((p.x - le).abs() < 1e-4, "{settings}: pixel {p}");
            }
        }
    }
}

#[test]
fn course_cornell_boxes_match_the_cpu() {
    // Without next event estimation the small light is found by chance: more samples.
    for (scene, spp) in [
        ("hw3/cornellSimple.test", 32),
        ("hw3/cornellNEE.test", 8),
        ("hw4/cornellMIS.test", 8),
    ] {
        let Some(path) = shared_path(
            env!("CARGO_MANIFEST_DIR"),
            &format!("scenes/course/{scene}"),
        ) else {
            continue;
        };
        let loaded = load(&path, 32, 32);
        let Some(bias) = compare(scene, &loaded, spp, 12, 16) else {
            return;
        };
        assert!(bias < 0.25, "{scene}: the comparison is too weak ({bias})");
    }
}

#[test]
fn glass_and_glossy_spheres_match_the_cpu() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/");
    // glass.test's rough sphere, and made smooth.
    let glass = std::fs::read_to_string(format!("{dir}glass.test")).unwrap();
    assert!(glass.contains("roughness 0.2"));
    for (what, text) in [
        ("rough glass", glass.clone()),
        (
            "smooth glass",
            glass.replace("roughness 0.2", "roughness 0"),
        ),
    ] {
        let scene = load_text("glass", &text, 32, 32);
        let Some(bias) = compare(what, &scene, 8, 12, 16) else {
            return;
        };
        assert!(bias < 0.25, "{what}: the comparison is too weak ({bias})");
    }
    let glossy = load(std::path::Path::new(&format!("{dir}glossy.test")), 32, 16);
    if let Some(bias) = compare("glossy", &glossy, 8, 12, 16) {
        assert!(bias < 0.25, "glossy: the comparison is too weak ({bias})");
    }
}

#[test]
fn smooth_meshes_shade_with_their_vertex_normals_as_on_the_cpu() {
    // Three coarse spheres, diffuse, glossy GGX and glass, one of them mirrored (the
    // corners' order turns), over a floor under a quad light.
    let sphere = smooth_sphere(5, 8);
    let mut text = String::from(
        "size 32 32\nintegrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\n\
         maxdepth 4\ncamera 0 1 6 0 0 0 0 1 0 45\nquadLight -1 3 -1 0 0 2 2 0 0 8 8 8\n\
         maxverts 4\nvertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\nvertex -4 -1 4\n\
         diffuse 0.6 0.6 0.6\ntri 0 2 1\ntri 0 3 2\n",
    );
    for (at, material) in [
        ("-1.6 0 0\nscale -1 1 1", "diffuse 0.8 0.3 0.2"),
        (
            "0 0 -0.5",
            "brdf ggx\ndiffuse 0.1 0.1 0.1\nspecular 0.7 0.7 0.7\nroughness 0.3",
        ),
        (
            "1.6 0 0",
            "brdf phong\ndiffuse 0 0 0\nspecular 0 0 0\ntransmission 1 1 1\nior 1.5",
        ),
    ] {
        text += &format!("pushTransform\ntranslate {at}\n{material}\n{sphere}popTransform\n");
    }
    let scene = load_text("smooth", &text, 32, 32);
    let Some(bias) = compare("smooth spheres", &scene, 8, 12, 16) else {
        return;
    };
    assert!(
        bias < 0.25,
        "smooth spheres: the comparison is too weak ({bias})"
    );
}

#[test]
fn rough_glass_filling_the_view_matches_the_cpu() {
    // A rough glass sphere seen close up over a checkered floor under a sky and a quad
    // light, by 8 x 8 blocks: its reflection and refraction lobes, their weights and NEE
    // through it.
    let mut floor = String::from("maxverts 100\n");
    for k in 0..25 {
        let (x, z) = ((k % 5) as f32 - 2.5, (k / 5) as f32 - 3.5);
        floor += &format!(
            "vertex {x} -1 {z}\nvertex {} -1 {z}\nvertex {} -1 {}\nvertex {x} -1 {}\n",
            x + 1.0,
            x + 1.0,
            z + 1.0,
            z + 1.0
        );
        let grey = if k % 2 == 0 { 0.8 } else { 0.1 };
        let v = 4 * k;
        floor += &format!(
            "diffuse {grey} {grey} {grey}\ntri {v} {} {}\ntri {v} {} {}\n",
            v + 2,
            v + 1,
            v + 3,
            v + 2
        );
    }
    for roughness in [0.15, 0.5] {
        let text = format!(
            "size 32 32\nintegrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\n\
             maxdepth 6\ncamera 0 0.6 2.8 0 -0.3 0 0 1 0 45\nenvcolor 0.3 0.35 0.4\n\
             quadLight -2 2 -1 0 0 1 1 0 0 6 6 6\n{floor}\
             brdf ggx\nroughness {roughness}\ntransmission 1 1 1\nior 1.5\nsphere 0 0 0 1\n"
        );
        let what = format!("rough glass {roughness}");
        let scene = load_text("rough-glass", &text, 32, 32);
        let Some(bias) = compare(&what, &scene, 32, 12, 8) else {
            return;
        };
        assert!(bias < 0.25, "{what}: the comparison is too weak ({bias})");
    }
}

#[test]
fn the_metallic_roughness_material_matches_the_cpu() {
    // brdf pbr spheres from rough dielectric to smooth metal under a sky and a quad light,
    // and a thin transmitting sheet (smooth and rough) in front of the floor; ior 2.5 (f0
    // 0.18) so that the dielectric Fresnel terms weigh.
    let mut text = String::from(
        "size 32 32\nintegrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\n\
         maxdepth 4\ncamera 0 1 6 0 0 0 0 1 0 50\nenvcolor 0.3 0.35 0.4\n\
         quadLight -1 3 -1 0 0 1 1 0 0 6 6 6\n\
         maxverts 8\nvertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\nvertex -4 -1 4\n\
         vertex -1.5 -1 1.5\nvertex 1.5 -1 1.5\nvertex 1.5 0.2 1.5\nvertex -1.5 0.2 1.5\n\
         diffuse 0.6 0.6 0.6\ntri 0 2 1\ntri 0 3 2\nbrdf pbr\nior 2.5\n",
    );
    for (i, (metallic, roughness, colour)) in [
        (0.0, 0.5, "0.8 0.2 0.2"),
        (1.0, 0.3, "0.9 0.7 0.3"),
        (1.0, 0.0, "0.9 0.9 0.9"),
        (0.5, 0.8, "0.3 0.5 0.8"),
    ]
    .into_iter()
    .enumerate()
    {
        let x = -2.1 + 1.4 * i as f32;
        text += &format!(
            "diffuse {colour}\nmetallic {metallic}\nroughness {roughness}\nsphere {x} -0.4 -0.5 0.6\n"
        );
    }
    for roughness in [0.0, 0.4] {
        let scene = load_text(
            "pbr",
            &format!(
                "{text}metallic 0\nroughness {roughness}\ndiffuse 0.9 0.9 0.9\n\
                 transmission 0.8 0.8 0.8\ntri 4 5 6\ntri 4 6 7\n"
            ),
            32,
            32,
        );
        let what = format!("brdf pbr, sheet roughness {roughness}");
        let Some(bias) = compare(&what, &scene, 16, 12, 8) else {
            return;
        };
        assert!(bias < 0.25, "{what}: the comparison is too weak ({bias})");
    }
}

#[test]
fn what_the_gpu_lacks_is_refused_by_name() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/");
    // Shipped scenes from their own folder (they name files beside them), others as text.
    let file = |name: &str| load(std::path::Path::new(&format!("{dir}{name}")), 8, 8);
    let base = "size 8 8\nintegrator pathtracer\ncamera 0 0 4 0 0 0 0 1 0 45\n\
                quadLight -1 2 -1 0 0 2 2 0 0 1 1 1\n";
    let text = |name: &str, text: String| load_text(name, &text, 8, 8);
    for (what, scene, named) in [
        // Textured, under the ray tracer: only the path and direct kernels look textures up.
        (
            "orthographic.test",
            file("orthographic.test"),
            "textures, cut-outs and one-sided surfaces under the raytracer integrator",
        ),
        (
            "a thin pane",
            text(
                "pane",
                format!("{base}transmission 1 1 1\nior 1\nsphere 0 0 0 1\n"),
            ),
            "thin panes",
        ),
    ] {
        match penumbra_gpu::prepare(&scene) {
            Err(GpuError::Unsupported(refused)) => {
                assert!(
                    refused.contains(named),
                    "{what}: refused for {refused}, not {named}"
                )
            }
            Err(e) => panic!("{what}: {e}"),
            Ok(_) => panic!("{what}: accepted"),
        }
    }
}

#[test]
fn a_partial_sphere_is_refused_by_name_and_a_whole_one_is_not() {
    let text = |clip: &str| {
        format!(
            "size 8 8\ncamera 0 0 5 0 0 0 0 1 0 45\nintegrator pathtracer\nsphere 0 0 0 1{clip}\n"
        )
    };
    let partial = load_text("partial-sphere", &text(" -1 0.5 270"), 8, 8);
    match penumbra_gpu::prepare(&partial) {
        Err(GpuError::Unsupported(what)) => assert!(what.contains("partial spheres"), "{what}"),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("a partial sphere was accepted"),
    }
    let whole = load_text("whole-sphere", &text(" -1 1 360"), 8, 8);
    assert!(penumbra_gpu::prepare(&whole).is_ok());
}

#[test]
fn gpu_hits_match_the_cpu_on_the_bunny_and_on_spheres() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/");
    let glossy = load(std::path::Path::new(&format!("{dir}glossy.test")), 8, 8);
    conforms("glossy.test (spheres, quads)", &glossy, 20_000);
    let ellipsoids = "size 8 8\ncamera 0 0 6 0 0 0 0 1 0 45\nquadLight -1 2 -1 0 0 2 2 0 0 1 1 1\n\
        pushTransform\ntranslate 1 0 0\nrotate 0 0 1 30\nscale 2 0.5 1\nsphere 0 0 0 1\npopTransform\n\
        pushTransform\nscale -1 1 1\nsphere 1 1 0 0.5\npopTransform\n\
        maxverts 3\nvertex -3 -1 -3\nvertex 3 -1 -3\nvertex 0 -1 3\ntri 0 1 2\n";
    conforms(
        "ellipsoids",
        &load_text("ellipsoids", ellipsoids, 8, 8),
        20_000,
    );
    let Some(bunny) = shared_path(env!("CARGO_MANIFEST_DIR"), "models/bunny/bunny.obj") else {
        return;
    };
    conforms("bunny", &load(&bunny, 8, 8), 20_000);
}

#[test]
fn renders_in_one_process_share_a_device_and_its_kernels() {
    if gpu().is_none() {
        return;
    }
    let scene = load_text(
        "shared-device",
        "size 8 8\nintegrator pathtracer\ncamera 0 0 4 0 0 0 0 1 0 45\n\
         quadLight -1 2 -1 0 0 2 2 0 0 1 1 1\nsphere 0 0 0 1\n",
        8,
        8,
    );
    let job = || match penumbra_gpu::place(penumbra_gpu::Device::Gpu, &scene, &[]) {
        Ok(penumbra_gpu::Placement::Gpu(job)) => job,
        Ok(_) => panic!("placed on the CPU"),
        Err(e) => panic!("{e}"),
    };
    let (first, second) = (job(), job());
    assert!(std::sync::Arc::ptr_eq(first.device(), second.device()));
    let options = penumbra::RenderOptions {
        spp: Some(4),
        ..Default::default()
    };
    let render = |job: Box<penumbra_gpu::GpuJob>| {
        let r = job.render(
            &scene,
            &options,
            &|_, _| {},
            Default::default(),
            Default::default(),
        );
        r.unwrap().image
    };
    let (a, b) = (render(first), render(second));
    // One device, one compiled kernel, the same image.
    assert_eq!(a.beauty.pixels, b.beauty.pixels);
}
