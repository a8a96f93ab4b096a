//! Cylinders, cones, boxes and disks on the GPU (`kernels/shapes.wgsl`), and polygons (their
//! triangulations), against the CPU's:
//! nearest hits ray by ray (`support::conforms`: the same object, part and distance), and rendered scenes by block
//! means under the path tracer and pixel by pixel under the ray tracer.

mod support;

use penumbra_gpu::GpuError;
use std::path::Path;
use support::*;

/// Every kind in the `.test` format, placed by rotations, non-uniform scales and a mirror;
/// a star-shaped polygon and an emissive one.
const SHAPES: &str = "camera 0 3 8 0 0.6 0 0 1 0 40\n\
    directional 0.3 1 0.6 2.5 2.5 2.5\nenvcolor 0.2 0.22 0.25\n\
    diffuse 0.6 0.6 0.6\nbox -5 -0.2 -4 5 0 5\n\
    diffuse 0.75 0.2 0.15\ncylinder -2.6 0 0 0.6 1.6\n\
    pushTransform\ntranslate -1.1 0.45 1.6\nrotate 1 0 0 90\nscale 1 1 0.6\n\
    diffuse 0.9 0.9 0.9\ncylinder 0 -0.6 0 0.45 1.2 open\npopTransform\n\
    diffuse 0.2 0.65 0.25\ncone 0 0 -0.5 0.8 2.0\n\
    pushTransform\ntranslate 1.2 0.3 1.8\nscale -1 1 1\nrotate 0 0 1 70\n\
    cone 0 -0.3 0 0.3 0.9 open\npopTransform\n\
    pushTransform\ntranslate 2.3 0.6 0.2\nrotate 0 1 0 35\nscale 1.2 0.6 0.8\n\
    diffuse 0.2 0.3 0.8\nbox -0.5 -1 -0.5 0.5 1 0.5\npopTransform\n\
    diffuse 0.85 0.75 0.2\ndisk -0.2 0.01 2.6 0 1 0 0.5\n\
    pushTransform\ntranslate 0.6 1.6 -1\nrotate 1 0 0 60\nscale 1 2 1\n\
    disk 0 0 0 0 0 1 0.4\npopTransform\n\
    vertex 0 1 0\nvertex 0.24 0.33 0\nvertex 0.95 0.31 0\nvertex 0.38 -0.12 0\n\
    vertex 0.59 -0.81 0\nvertex 0 -0.4 0\nvertex -0.59 -0.81 0\nvertex -0.38 -0.12 0\n\
    vertex -0.95 0.31 0\nvertex -0.24 0.33 0\n\
    pushTransform\ntranslate -1.2 2.3 -1.2\nrotate 0 1 0 25\nscale 0.7 0.7 0.7\n\
    diffuse 0.8 0.7 0.2\npolygon 0 1 2 3 4 5 6 7 8 9\npopTransform\n\
    vertex -1 3.5 -1\nvertex 1 3.5 -1\nvertex 0 3.5 1\n\
    diffuse 0 0 0\nemission 2 1.8 1.5\npolygon 10 11 12\nemission 0 0 0\n";

/// pbrt's cut shapes: tubes of `phimax`, a disk with a hole and a disk sector.
const PBRT_SHAPES: &str = "LookAt 0 1 -6  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 45\n\
    WorldBegin\nLightSource \"distant\" \"point3 to\" [0 -1 1] \"rgb L\" [3 3 3]\n\
    Material \"diffuse\" \"rgb reflectance\" [0.7 0.5 0.3]\n\
    AttributeBegin\nTranslate -1.5 0 0\nRotate 70 1 0 0\n\
    Shape \"cylinder\" \"float radius\" 0.6 \"float zmin\" -0.8 \"float zmax\" 0.8 \"float phimax\" 250\n\
    AttributeEnd\n\
    AttributeBegin\nTranslate 0.2 0 0\nRotate -30 0 1 0\n\
    Shape \"disk\" \"float radius\" 0.8 \"float innerradius\" 0.35\nAttributeEnd\n\
    AttributeBegin\nTranslate 1.6 0.2 0.5\nRotate 20 1 0 0\n\
    Shape \"disk\" \"float radius\" 0.7 \"float phimax\" 200\nAttributeEnd\n\
    AttributeBegin\nTranslate 0 -1 0\nRotate -90 1 0 0\n\
    Shape \"disk\" \"float radius\" 5\nAttributeEnd\n";

fn shapes_scene(integrator: &str, size: u32) -> penumbra::Scene {
    let text = format!("size {size} {size}\nintegrator {integrator}\nmaxdepth 3\n{SHAPES}");
    load_text(&format!("shapes-{integrator}"), &text, size, size)
}

fn pbrt_scene() -> penumbra::Scene {
    let path =
        std::env::temp_dir().join(format!("penumbra-gpu-shapes-{}.pbrt", std::process::id()));
    std::fs::write(&path, PBRT_SHAPES).unwrap();
    let scene = load(&path, 16, 16);
    let _ = std::fs::remove_file(&path);
    scene
}

#[test]
fn gpu_hits_on_shapes_match_the_cpu() {
    conforms(
        "cylinders, cones, boxes, disks",
        &shapes_scene("pathtracer", 8),
        40_000,
    );
    conforms("pbrt's cut tubes and disks", &pbrt_scene(), 40_000);
}

#[test]
fn shapes_under_the_path_tracer_match_the_cpu() {
    let scene = shapes_scene("pathtracer", 32);
    let Some(bias) = compare("shapes, path tracer", &scene, 32, 16, 8) else {
        return;
    };
    assert!(bias < 0.15, "shapes: the comparison is too weak ({bias})");
    let Some(bias) = compare("pbrt's cut shapes", &pbrt_scene(), 16, 12, 4) else {
        return;
    };
    assert!(
        bias < 0.15,
        "pbrt shapes: the comparison is too weak ({bias})"
    );
}

#[test]
fn shapes_under_the_ray_tracer_match_the_cpu_pixel_by_pixel() {
    let Some(gpu) = gpu() else { return };
    let scene = shapes_scene("raytracer", 48);
    assert_per_pixel(
        "shapes, ray tracer",
        &render_gpu(&gpu, &scene, 1, 1),
        &render_cpu(&scene, 1, 1),
    );
}

/// Every shape as a light: a cylinder, a cone, a box and an ellipsoid glowing (the box
/// two-sided), over a floor and a sphere that catch their light, seen directly, sampled by
/// next event estimation and weighed by MIS on the rays that hit them.
#[test]
fn shapes_as_lights_match_the_cpu() {
    let text = "size 32 32\nintegrator pathtracer\nnexteventestimation mis\nmaxdepth 3\n\
        camera 0 2.5 6 0 0.5 0 0 1 0 45\n\
        diffuse 0.7 0.7 0.7\nbox -4 -0.2 -4 4 0 4\nsphere 0 0.6 0 0.6\n\
        diffuse 0 0 0\nemission 3 1 0.5\n\
        pushTransform\ntranslate -1.8 0.5 -0.5\nrotate 0 0 1 40\nscale 1 1.5 0.6\n\
        cylinder 0 -0.4 0 0.25 0.8\npopTransform\n\
        emission 0.5 2 1\ncone 1.6 0 -0.8 0.4 1.2\n\
        twosided on\nemission 1 1 3\n\
        pushTransform\ntranslate 0.9 1.8 0.6\nrotate 1 1 0 30\nbox -0.2 -0.2 -0.2 0.2 0.2 0.2\n\
        popTransform\ntwosided off\n\
        emission 2.5 2 0.5\n\
        pushTransform\ntranslate -0.6 1.9 1.2\nrotate 0 0 1 30\nscale 1.8 0.5 0.9\n\
        sphere 0 0 0 0.3\npopTransform\n";
    let scene = load_text("shape-lights", text, 32, 32);
    let Some(bias) = compare("shapes as lights", &scene, 32, 16, 8) else {
        return;
    };
    assert!(
        bias < 0.15,
        "shape lights: the comparison is too weak ({bias})"
    );
}

#[test]
fn the_primitives_example_matches_the_cpu() {
    // scenes/primitives.test: every primitive of the course, a disk light and a triangle
    // polygon light.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/primitives.test");
    let scene = load(&path, 40, 30);
    let Some(bias) = compare("primitives.test", &scene, 16, 16, 10) else {
        return;
    };
    assert!(
        bias < 0.15,
        "primitives.test: the comparison is too weak ({bias})"
    );
}

#[test]
fn what_the_shapes_lack_is_refused_by_name() {
    let refusal = |scene: &penumbra::Scene| match penumbra_gpu::prepare(scene) {
        Err(GpuError::Unsupported(what)) => what,
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted"),
    };
    let both = PBRT_SHAPES.replace(
        "\"float innerradius\" 0.35",
        "\"float innerradius\" 0.35 \"float phimax\" 300",
    );
    let path = std::env::temp_dir().join(format!("penumbra-gpu-cut-{}.pbrt", std::process::id()));
    std::fs::write(&path, both).unwrap();
    let scene = load(Path::new(&path), 8, 8);
    let _ = std::fs::remove_file(&path);
    assert!(refusal(&scene).contains("both a hole and a cut"));
    let textured = load_text(
        "textured-polygon",
        "size 8 8\nintegrator pathtracer\ncamera 0 0 5 0 0 0 0 1 0 45\n\
         checkerboard board 1 1 1 0 0 0 4 4\ndiffusemap board\n\
         vertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\npolygon 0 1 2 3\n",
        8,
        8,
    );
    assert!(refusal(&textured).contains("textures, cut-outs and one-sided surfaces on polygons"));
}
