//! Motion blur on the GPU (`kernels/motion.wgsl`): moving objects of every kind against the
//! CPU's, nearest hits ray by ray at fixed times and rendered scenes by block means.

mod support;

use std::path::Path;
use support::*;

/// Objects moving in every way the format allows, one of each kind the GPU records differ
/// by: a checkered sphere flying and rising (texture coordinates about the centre it was
/// built at), a smooth mesh sphere turning and shrinking (vertex normals moved by the
/// inverse transpose), an ellipsoid turning, a box and a cone sliding, over a static floor.
fn moving_scene(integrator: &str, size: u32) -> penumbra::Scene {
    let text = format!(
        "size {size} {size}\nintegrator {integrator}\nmaxdepth 3\nshutter 0 1\n\
         camera 0 2.5 7 0 0.6 0 0 1 0 40\n\
         directional 0.3 1 0.6 2.5 2.5 2.5\nenvcolor 0.2 0.22 0.25\n\
         diffuse 0.6 0.6 0.6\nbox -5 -0.2 -4 5 0 5\n\
         checkerboard checks 0.9 0.2 0.1 0.1 0.2 0.9 6 3\n\
         diffuse 1 1 1\ndiffusemap checks\n\
         pushTransform\ntranslate -2 0.7 0.5\nmotionTranslate 1.6 0.5 0\n\
         sphere 0 0 0 0.55\npopTransform\ndiffusemap none\n\
         diffuse 0.8 0.8 0.8\n\
         pushTransform\ntranslate 0.6 0.8 0.3\nmotionRotate 0 1 1 80\nmotionScale 0.6 0.6 0.6\n\
         {}popTransform\n\
         diffuse 0.3 0.7 0.3\n\
         pushTransform\ntranslate 2.2 0.8 -0.5\nmotionRotate 0 0 1 70\nscale 1 0.4 0.4\n\
         sphere 0 0 0 0.9\npopTransform\n\
         diffuse 0.2 0.3 0.8\n\
         pushTransform\nmotionTranslate 0 0.8 -0.6\nbox -1.4 0 -2 -0.6 0.6 -1.2\npopTransform\n\
         diffuse 0.85 0.7 0.2\n\
         pushTransform\nmotionTranslate -0.8 0 0.4\nmotionRotate 1 0 0 40\n\
         cone 1.6 0 1.6 0.35 0.9\npopTransform\n",
        smooth_sphere(6, 10)
    );
    load_text(&format!("motion-{integrator}-{size}"), &text, size, size)
}

#[test]
fn gpu_hits_on_moving_objects_match_the_cpu_at_each_time() {
    let scene = moving_scene("pathtracer", 8);
    for time in [0.0, 0.3, 0.75, 1.0] {
        conforms_at(&format!("moving objects at {time}"), &scene, 20_000, time);
    }
}

#[test]
fn moving_objects_under_the_path_tracer_match_the_cpu() {
    let scene = moving_scene("pathtracer", 32);
    let Some(bias) = compare("moving objects, path tracer", &scene, 32, 16, 8) else {
        return;
    };
    assert!(bias < 0.08, "motion: the comparison is too weak ({bias})");
}

#[test]
fn the_motion_blur_example_matches_the_cpu() {
    // scenes/motion_blur.test: the course's ray tracer, a ball flying, a bar turning and a
    // sphere shrinking.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/motion_blur.test");
    let scene = load(&path, 48, 27);
    let Some(bias) = compare("motion_blur.test", &scene, 48, 8, 6) else {
        return;
    };
    assert!(
        bias < 0.12,
        "motion_blur.test: the comparison is too weak ({bias})"
    );
}
