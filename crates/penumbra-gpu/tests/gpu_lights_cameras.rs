//! The GPU backend's lights, cameras and pixel filters against the CPU renderer in
//! expectation (and a closed form), on lavapipe or any adapter: point, spot and directional
//! lights, the environment, two-sided and spherical emitters, the orthographic camera and the
//! tabulated filters. Images are tiny so that the suite stays quick on CPU Vulkan.

mod support;

use support::*;

#[test]
fn point_spot_and_directional_lights_match_the_cpu() {
    // Each punctual kind beside a quad light, so that next event estimation splits its
    // numbers between punctual lights and emitters; then the punctual lights alone. A glossy
    // sphere and a diffuse floor, the point light attenuated.
    let lights = "attenuation 1 0.2 0.1\npoint -1.5 2 1 6 5 4\nattenuation 1 0 0\n\
                  spot 1.5 2.5 0 -0.3 -1 0 8 8 10 20 35\ndirectional 1 2 1 0.3 0.35 0.4\n";
    let geometry = "maxverts 4\nvertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\nvertex -4 -1 4\n\
                    diffuse 0.6 0.6 0.6\ntri 0 2 1\ntri 0 3 2\n\
                    brdf ggx\ndiffuse 0.3 0.1 0.1\nspecular 0.5 0.5 0.5\nroughness 0.25\n\
                    sphere 0 0 0 1\n";
    for (what, quad) in [
        (
            "punctual and quad lights",
            "quadLight -3 3 -1 0 0 1 1 0 0 6 6 6\n",
        ),
        ("punctual lights alone", ""),
    ] {
        let text = format!(
            "size 32 32\nintegrator pathtracer\nnexteventestimation mis\n\
             importancesampling brdf\nmaxdepth 3\ncamera 0 1.5 6 0 0 0 0 1 0 45\n\
             {lights}{quad}{geometry}"
        );
        let scene = load_text("punctual", &text, 32, 32);
        let Some(bias) = compare(what, &scene, 8, 12, 16) else {
            return;
        };
        assert!(bias < 0.25, "{what}: the comparison is too weak ({bias})");
    }
    // pbrt-v4's spot, which fades by smoothstep rather than glTF's square.
    let pbrt = "LookAt 0 1.5 6  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 45\n\
        Film \"rgb\" \"integer xresolution\" 32 \"integer yresolution\" 32\n\
        Integrator \"path\" \"integer maxdepth\" 3\nPixelFilter \"box\"\nWorldBegin\n\
        LightSource \"spot\" \"point3 from\" [0 3 0] \"point3 to\" [0.5 -1 0] \n\
            \"float coneangle\" 40 \"float conedeltaangle\" 25 \"rgb I\" [10 10 10]\n\
        Material \"diffuse\" \"rgb reflectance\" [0.6 0.6 0.6]\n\
        Shape \"trianglemesh\" \"integer indices\" [0 2 1 0 3 2]\n\
            \"point3 P\" [-4 -1 -4 4 -1 -4 4 -1 4 -4 -1 4]\n";
    let path = std::env::temp_dir().join(format!(
        "penumbra-gpu-test-{}-spot.pbrt",
        std::process::id()
    ));
    std::fs::write(&path, pbrt).unwrap();
    let scene = load(&path, 32, 32);
    let _ = std::fs::remove_file(&path);
    if let Some(bias) = compare("pbrt spot", &scene, 8, 12, 16) {
        assert!(
            bias < 0.25,
            "pbrt spot: the comparison is too weak ({bias})"
        );
    }
}

#[test]
fn gaussian_and_mitchell_filters_match_the_cpu() {
    // The edges of a bright light seen directly, over a diffuse floor, compared by 2 x 2
    // blocks: where the filter spreads a sample, and Mitchell's negative lobes, show there.
    for filter in ["gaussian", "mitchell", "gaussian 2.5"] {
        let text = format!(
            "size 16 16\nintegrator pathtracer\nnexteventestimation mis\nmaxdepth 2\n\
             filter {filter}\ncamera 0 0.5 4 0 0 0 0 1 0 40\n\
             quadLight -0.7 -0.3 0 1.2 0.3 0 0.2 1.1 0.3 5 4 3\n\
             maxverts 4\nvertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\nvertex -4 -1 4\n\
             diffuse 0.6 0.6 0.6\ntri 0 2 1\ntri 0 3 2\n"
        );
        let scene = load_text("filter", &text, 16, 16);
        let Some(bias) = compare(filter, &scene, 128, 12, 2) else {
            return;
        };
        assert!(bias < 0.25, "{filter}: the comparison is too weak ({bias})");
    }
}

#[test]
fn the_orthographic_camera_matches_the_cpu() {
    // glossy.test's spheres seen along parallel rays from the side, off the view's centre.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/");
    let glossy = std::fs::read_to_string(format!("{dir}glossy.test")).unwrap();
    let scene = load_text(
        "orthographic",
        &format!("{glossy}\northocamera 1 2 8 0.5 0 0 0 1 0 4\n"),
        32,
        16,
    );
    assert!(matches!(
        scene.camera,
        penumbra::camera::Camera::Orthographic(_)
    ));
    let Some(bias) = compare("orthographic", &scene, 8, 12, 16) else {
        return;
    };
    assert!(
        bias < 0.25,
        "orthographic: the comparison is too weak ({bias})"
    );
}

#[test]
fn environment_light_matches_the_cpu() {
    let map =
        std::env::temp_dir().join(format!("penumbra-gpu-test-{}-sky.exr", std::process::id()));
    write_sky(&map);
    let geometry = "maxverts 4\nvertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\nvertex -4 -1 4\n\
                    diffuse 0.6 0.6 0.6\ntri 0 2 1\ntri 0 3 2\n\
                    brdf ggx\ndiffuse 0.2 0.1 0.1\nspecular 0.6 0.6 0.6\nroughness 0.2\n\
                    sphere -0.8 0 0 0.9\nbrdf phong\nspecular 0 0 0\ndiffuse 0.7 0.7 0.7\n\
                    sphere 1.1 -0.2 0.3 0.8\n";
    for (what, lights, nee) in [
        // The image, turned, beside a quad light: NEE splits its numbers between them.
        (
            "envmap and quad light",
            format!(
                "envmap {} 1 30\nquadLight -1 3 -1 0 0 1 1 0 0 4 4 4\n",
                map.display()
            ),
            "mis",
        ),
        (
            "envmap alone, NEE on",
            format!("envmap {} 0.5 -100\n", map.display()),
            "on",
        ),
        (
            "envcolor, unseen by the camera",
            "envcolor 0.5 0.6 0.7\nenvvisible off\n".into(),
            "mis",
        ),
    ] {
        let text = format!(
            "size 32 32\nintegrator pathtracer\nnexteventestimation {nee}\n\
             importancesampling brdf\nmaxdepth 3\ncamera 0 1 6 0 0.2 0 0 1 0 50\n\
             {lights}{geometry}"
        );
        let scene = load_text("environment", &text, 32, 32);
        assert!(scene.environment.is_some(), "{what}");
        let Some(bias) = compare(what, &scene, 16, 12, 16) else {
            break;
        };
        assert!(bias < 0.25, "{what}: the comparison is too weak ({bias})");
    }
    let _ = std::fs::remove_file(&map);
}

#[test]
fn two_sided_emitters_light_both_sides_as_on_the_cpu() {
    // An emissive square standing across a floor, seen obliquely so that both of its faces
    // and the floor on both sides show; under NEE on, light from its back reaches the floor
    // only through light samples.
    for nee in ["on", "mis"] {
        let text = format!(
            "size 32 32\nintegrator pathtracer\nnexteventestimation {nee}\nmaxdepth 2\n\
             camera 3 2.5 4 0 0 0 0 1 0 50\n\
             maxverts 8\nvertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\nvertex -4 -1 4\n\
             vertex 0 -0.5 -1\nvertex 0 -0.5 1\nvertex 0 1 1\nvertex 0 1 -1\n\
             diffuse 0.6 0.6 0.6\ntri 0 2 1\ntri 0 3 2\n\
             diffuse 0 0 0\nemission 3 2.5 2\ntwosided on\ntri 4 5 6\ntri 4 6 7\n"
        );
        let scene = load_text("two-sided", &text, 32, 32);
        assert!(scene.emitters.iter().all(|e| e.two_sided));
        let what = format!("two-sided square, NEE {nee}");
        let Some(bias) = compare(&what, &scene, 8, 12, 16) else {
            return;
        };
        assert!(bias < 0.25, "{what}: the comparison is too weak ({bias})");
    }
}

#[test]
fn emissive_spheres_match_the_closed_form_and_the_cpu() {
    let Some(gpu) = gpu() else { return };
    // Inside a two-sided emissive sphere of radiance le, a white diffuse sphere (filling the
    // view) has radiance le everywhere: light samples from inside are drawn by area.
    let le = 0.5;
    for nee in ["on", "mis"] {
        let text = format!(
            "size 16 16\nintegrator pathtracer\nnexteventestimation {nee}\nmaxdepth 4\n\
             camera 0 0 1.5 0 0 0 0 1 0 40\ndiffuse 0 0 0\nemission {le} {le} {le}\n\
             twosided on\nsphere 0 0 0 8\nemission 0 0 0\ntwosided off\ndiffuse 1 1 1\n\
             sphere 0 0 0 1\n"
        );
        let scene = load_text("sphere-furnace", &text, 16, 16);
        let image = render_gpu(&gpu, &scene, 128, 1);
        let values: Vec<f64> = image.pixels.iter().map(|p| p.x as f64).collect();
        let (mean, var) = mean_var(&values);
        let se = (var / values.len() as f64).sqrt();
        assert!(
            (mean - le).abs() <= 5.0 * se + 1e-4,
            "NEE {nee}: mean {mean} (standard error {se}), expected {le}"
        );
    }
    // Sphere lights near and far, seen directly, over a floor and beside a glossy sphere:
    // the cone of directions they subtend.
    for nee in ["on", "mis"] {
        let text = format!(
            "size 32 32\nintegrator pathtracer\nnexteventestimation {nee}\nmaxdepth 3\n\
             camera 0 1.5 6 0 0 0 0 1 0 50\n\
             maxverts 4\nvertex -4 -1 -4\nvertex 4 -1 -4\nvertex 4 -1 4\nvertex -4 -1 4\n\
             diffuse 0.6 0.6 0.6\ntri 0 2 1\ntri 0 3 2\n\
             brdf ggx\ndiffuse 0.1 0.1 0.1\nspecular 0.6 0.6 0.6\nroughness 0.3\n\
             sphere 0.8 -0.2 0 0.8\nbrdf phong\nspecular 0 0 0\ndiffuse 0 0 0\n\
             emission 6 5 4\nsphere -1.2 -0.5 0.5 0.4\nemission 40 40 50\nsphere 1 4 -2 0.15\n"
        );
        let scene = load_text("sphere-lights", &text, 32, 32);
        let what = format!("sphere lights, NEE {nee}");
        let Some(bias) = compare(&what, &scene, 32, 12, 8) else {
            return;
        };
        assert!(bias < 0.25, "{what}: the comparison is too weak ({bias})");
    }
}
