//! The GPU's other integrators against the CPU's: the course's ray tracer and
//! `analyticdirect` pixel by pixel (deterministic per camera ray, and at one sample per pixel
//! both renderers shoot through the pixel centre), the ray tracer at several samples and
//! `direct` in expectation by block means. Images are small so that lavapipe takes seconds.

mod support;

use penumbra::test_support::shared_path;
use penumbra::{Image, Scene};
use support::*;

/// The course scene `rel` (under the shared scenes) at `width` x `height`, or `None` after a
/// logged skip where the shared folder is missing.
fn course(rel: &str, width: u32, height: u32) -> Option<Scene> {
    let path = shared_path(env!("CARGO_MANIFEST_DIR"), &format!("scenes/course/{rel}"))?;
    Some(load(&path, width, height))
}

/// One-sample renders of `scene` on both devices, compared pixel by pixel.
fn per_pixel(what: &str, scene: &Scene) -> Option<usize> {
    let gpu = gpu()?;
    Some(assert_per_pixel(
        what,
        &render_gpu(&gpu, scene, 1, 1),
        &render_cpu(scene, 1, 1),
    ))
}

#[test]
fn course_ray_tracer_scenes_match_the_cpu_pixel_by_pixel() {
    // Point and directional lights with shadows, Blinn-Phong of several exponents, ambient
    // and emission terms, mirror chains to maxdepth 5, a thousand spheres.
    for rel in [
        "hw1/scene1.test",
        "hw1/scene4-emission.test",
        "hw1/scene4-specular.test",
        "hw1/scene5.test",
        "hw1/scene6.test",
    ] {
        let Some(scene) = course(rel, 64, 48) else {
            continue;
        };
        if per_pixel(rel, &scene).is_none() {
            return;
        }
    }
    // The shipped classic: attenuation, an ellipsoid under a rotation, mirror tiles.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/classic.test");
    let scene = load(std::path::Path::new(path), 64, 36);
    per_pixel("classic.test", &scene);
}

/// A glass sphere (refraction with total internal reflection inside it) and a mirror sphere
/// over a glossy floor, lit by an attenuated point light, a spot and a directional light.
fn glass_scene(settings: &str) -> String {
    format!(
        "size 48 36\ncamera 0 1.2 5 0 0 0 0 1 0 45\n{settings}\n\
         attenuation 1 0.1 0.05\npoint 2 4 3 1 0.9 0.8\nattenuation 1 0 0\n\
         spot -3 3 2 0.6 -0.6 -0.3 3 3 4 15 30\ndirectional -1 1 1 0.2 0.2 0.3\n\
         ambient 0.05 0.05 0.05\nmaxverts 4\nvertex -6 -1 -6\nvertex 6 -1 -6\n\
         vertex 6 -1 6\nvertex -6 -1 6\ndiffuse 0.5 0.6 0.4\nspecular 0.3 0.3 0.3\n\
         shininess 30\ntri 0 2 1\ntri 0 3 2\ndiffuse 0.05 0.05 0.05\nspecular 0.1 0.1 0.1\n\
         transmission 0.85 0.85 0.85\nior 1.5\nshininess 80\nsphere -0.3 0 0 1\n\
         transmission 0 0 0\ndiffuse 0.2 0.1 0.1\nspecular 0.7 0.7 0.7\n\
         sphere 1.6 -0.4 -1 0.6\nambient 0.3 0 0.3\nemission 0.2 0.2 0\n\
         specular 0 0 0\nsphere -1.5 1.5 -3 0.5\n"
    )
}

#[test]
fn refraction_and_adaptive_depth_match_the_cpu_pixel_by_pixel() {
    let Some(gpu) = gpu() else { return };
    let mut on_cpu = Vec::new();
    for settings in [
        "maxdepth 8",
        "maxdepth 8\nadaptivedepth 0.1",
        "maxdepth 1",
        "maxdepth 8\nenvcolor 0.3 0.4 0.5\nenvvisible off",
    ] {
        let scene = load_text("glass", &glass_scene(settings), 48, 36);
        let cpu = render_cpu(&scene, 1, 1);
        let what = format!("glass, {}", settings.replace('\n', ", "));
        assert_per_pixel(&what, &render_gpu(&gpu, &scene, 1, 1), &cpu);
        on_cpu.push(cpu);
    }
    // The settings matter: deeper trees, the weight cut-off and the environment that mirror and
    // refracted rays see change many pixels.
    let changed = |a: &Image, b: &Image| {
        let n = a.pixels.iter().zip(&b.pixels);
        n.filter(|(p, q)| (**p - **q).abs().max_element() > 1e-3)
            .count()
    };
    assert!(
        changed(&on_cpu[0], &on_cpu[2]) > 100,
        "maxdepth changes nothing"
    );
    assert!(
        changed(&on_cpu[0], &on_cpu[1]) > 20,
        "adaptivedepth changes nothing"
    );
}

#[test]
fn smooth_meshes_ray_trace_with_their_vertex_normals_as_on_the_cpu() {
    // Coarse spheres with their exact vertex normals, Blinn-Phong, mirrored (the corners'
    // order turns) and of glass (interpolated normals facing away at the rim give way to the
    // geometric ones when refracting), over a mirror floor.
    let sphere = smooth_sphere(5, 8);
    let mut text = String::from(
        "size 48 36\nmaxdepth 5\ncamera 0 1 6 0 0 0 0 1 0 45\npoint 2 4 3 1 1 1\n\
         directional -1 1 1 0.3 0.3 0.3\nambient 0.05 0.05 0.05\nmaxverts 4\n\
         vertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\nvertex -4 -1 4\n\
         diffuse 0.4 0.4 0.4\nspecular 0.3 0.3 0.3\nshininess 20\ntri 0 2 1\ntri 0 3 2\n",
    );
    for (at, material) in [
        (
            "-1.6 0 0\nscale -1 1 1",
            "diffuse 0.8 0.3 0.2\nspecular 0.2 0.2 0.2",
        ),
        (
            "1.6 0 0",
            "diffuse 0 0 0\nspecular 0.1 0.1 0.1\ntransmission 0.9 0.9 0.9\nior 1.5",
        ),
    ] {
        text += &format!("pushTransform\ntranslate {at}\n{material}\n{sphere}popTransform\n");
    }
    let scene = load_text("smooth-whitted", &text, 48, 36);
    per_pixel("smooth spheres, ray traced", &scene);
}

#[test]
fn the_ray_tracer_at_several_samples_matches_the_cpu_in_expectation() {
    // Jittered positions over the pixel differ between the devices (the CPU stratifies them),
    // so the images agree in expectation: block means, Bonferroni over blocks.
    let scene = load_text(
        "glass-spp",
        &glass_scene("maxdepth 5\nfilter tent 1"),
        32,
        32,
    );
    let Some(bias) = compare("glass at 16 spp", &scene, 16, 8, 16) else {
        return;
    };
    assert!(bias < 0.05, "the comparison is too weak ({bias})");
}

#[test]
fn analytic_direct_lighting_matches_the_cpu_pixel_by_pixel() {
    if let Some(scene) = course("hw2/analytic.test", 64, 48) {
        if per_pixel("hw2/analytic.test", &scene).is_none() {
            return;
        }
    }
    // A triangle light, a two-sided quad, a sphere light straddling the horizon of the floor
    // and a point light, on a floor and a sphere (analytic.rs has no shadows), before a
    // background colour.
    let text = "size 48 36\nintegrator analyticdirect\ncamera 0 2 5 0 0 0 0 1 0 50\n\
                point 2 3 1 2 2 2\nmaxverts 7\nvertex -5 -1 -5\nvertex 5 -1 -5\n\
                vertex 5 -1 5\nvertex -5 -1 5\nvertex -2 1 -1\nvertex -1 1.5 -1\n\
                vertex -1.5 2 -0.5\ndiffuse 0.7 0.6 0.5\ntri 0 2 1\ntri 0 3 2\n\
                diffuse 0.4 0.5 0.8\nsphere 0.5 0 0 1\ndiffuse 0 0 0\nemission 4 3 2\n\
                tri 4 5 6\nemission 0 0 0\ntwosided on\nquadLight 1 2 -2 1 0 0 0 0.5 0.5 3 3 5\n\
                twosided off\nemission 5 5 5\nsphere -2.5 -0.8 1 0.4\nenvcolor 0.1 0.2 0.3\n";
    let scene = load_text("analytic", text, 48, 36);
    per_pixel("analyticdirect lights", &scene);
}

#[test]
fn course_direct_lighting_matches_the_cpu_in_expectation() {
    // Stratified 3 x 3 and 5 x 5 light samples from one and three quad lights.
    for (rel, spp) in [("hw2/direct3x3.test", 16), ("hw2/sphere.test", 8)] {
        let Some(scene) = course(rel, 32, 32) else {
            continue;
        };
        let Some(bias) = compare(rel, &scene, spp, 8, 16) else {
            return;
        };
        assert!(bias < 0.05, "{rel}: the comparison is too weak ({bias})");
    }
}

#[test]
fn direct_lighting_through_glass_and_of_rough_glass_matches_the_cpu() {
    // Smooth glass is looked through (maxdepth), rough glass lit from both sides, a glossy
    // and a metallic-roughness sphere lit by an emissive sphere, a quad and a point light.
    let text = "size 32 32\nintegrator direct\nlightsamples 4\nmaxdepth 4\n\
                camera 0 1 5 0 0 0 0 1 0 45\npoint -2 3 3 0.4 0.4 0.4\n\
                quadLight -1 3 -1 2 0 0 0 0 2 4 4 4\nmaxverts 4\nvertex -5 -1 -5\n\
                vertex 5 -1 -5\nvertex 5 -1 5\nvertex -5 -1 5\ndiffuse 0.6 0.6 0.6\n\
                tri 0 2 1\ntri 0 3 2\ndiffuse 0 0 0\ntransmission 1 1 1\nior 1.5\n\
                sphere -1 0 0.5 0.7\nbrdf ggx\nroughness 0.3\nsphere 0.9 0 0.5 0.6\n\
                transmission 0 0 0\ndiffuse 0.2 0.3 0.5\nspecular 0.5 0.5 0.5\n\
                sphere 0 -0.4 -1.5 0.6\nbrdf pbr\ndiffuse 0.9 0.6 0.3\nroughness 0.4\n\
                metallic 1\nsphere 1.8 -0.5 -1 0.5\nbrdf phong\ndiffuse 0 0 0\n\
                specular 0 0 0\nemission 6 4 2\nsphere -2.2 1.5 -1 0.3\n";
    let scene = load_text("direct-glass", text, 32, 32);
    let Some(bias) = compare("direct through glass", &scene, 48, 8, 16) else {
        return;
    };
    assert!(bias < 0.1, "the comparison is too weak ({bias})");
}

#[test]
fn direct_lighting_from_an_environment_matches_the_cpu() {
    // Light samples of the environment and scattering samples, by MIS, on Phong, GGX, the
    // metallic-roughness material and rough glass, and through smooth glass.
    let map = std::env::temp_dir().join(format!(
        "penumbra-gpu-test-{}-direct-sky.exr",
        std::process::id()
    ));
    write_sky(&map);
    let geometry = "maxverts 4\nvertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\n\
                    vertex -4 -1 4\ndiffuse 0.6 0.6 0.6\ntri 0 2 1\ntri 0 3 2\nbrdf ggx\n\
                    diffuse 0.2 0.1 0.1\nspecular 0.6 0.6 0.6\nroughness 0.2\n\
                    sphere -1.2 0 0 0.7\ndiffuse 0 0 0\nspecular 0 0 0\n\
                    transmission 1 1 1\nior 1.5\nroughness 0.3\nsphere 0.3 -0.3 0.8 0.5\n\
                    brdf phong\nsphere -0.3 0.9 -1 0.4\ntransmission 0 0 0\n\
                    diffuse 0.7 0.7 0.7\nsphere 1.3 -0.2 -0.3 0.7\nbrdf pbr\n\
                    diffuse 0.9 0.7 0.4\nmetallic 1\nroughness 0.3\nsphere 0 -0.6 -1.6 0.4\n";
    for (what, light) in [
        ("direct, envmap", format!("envmap {} 1 30\n", map.display())),
        (
            "direct, envcolor unseen by the camera",
            "envcolor 0.5 0.6 0.7\nenvvisible off\n".into(),
        ),
    ] {
        let text = format!(
            "size 32 32\nintegrator direct\nlightsamples 4\nlightstratify on\nmaxdepth 3\n\
             camera 0 1 6 0 0.2 0 0 1 0 50\n{light}{geometry}"
        );
        let scene = load_text("direct-sky", &text, 32, 32);
        let Some(bias) = compare(what, &scene, 16, 8, 16) else {
            break;
        };
        assert!(bias < 0.1, "{what}: the comparison is too weak ({bias})");
    }
    let _ = std::fs::remove_file(&map);
    // From inside rough glass, where the outward normals and the viewer's differ: light
    // samples toward the sky count (leaving them out costs 7 % of the light).
    let text = "size 16 16\nintegrator direct\nlightsamples 4\ncamera 0 0 0 0 0 -1 0 1 0 60\n\
                envcolor 1 1 1\nbrdf ggx\nroughness 0.8\ntransmission 1 1 1\nior 1.5\n\
                sphere 0 0 0 1\n";
    let scene = load_text("direct-inside", text, 16, 16);
    if let Some(bias) = compare("direct, inside rough glass", &scene, 64, 8, 8) {
        assert!(
            bias < 0.05,
            "inside rough glass: the comparison is too weak ({bias})"
        );
    }
}
