//! glTF material inputs beyond constants: the transmission texture and COLOR_0's alpha.

use super::super::tests::{parse, quad, textured_quad, Doc, SCENE};
use crate::math::{Ray, Vec3};

/// What a ray from the camera toward `p` finds: the material there with its textures
/// looked up, or `None` where it passes through.
fn shaded(scene: &crate::scene::Scene, p: Vec3) -> Option<crate::material::Material> {
    let eye = scene.camera.eye();
    let ray = Ray::new(eye, (p - eye).normalize());
    let hit = scene.intersect(&ray)?;
    let mut si = scene.surface(&ray, &hit);
    Some(*scene.shade(&ray, &hit, &mut si, 0.0))
}

#[test]
fn the_transmission_texture_is_its_red_channel_times_the_factor() {
    // The quadrant image's red channel: 1 top left and bottom right, 0 elsewhere.
    let json = textured_quad(
        r#","extensions":{"KHR_materials_transmission":{"transmissionFactor":0.5,"transmissionTexture":{"index":0}}}"#,
        "",
    );
    let parsed = parse(&json).unwrap();
    assert!(parsed.warnings.is_empty(), "{:?}", parsed.warnings);
    let scene = parsed.builder.build().unwrap();
    for (p, want) in [
        (Vec3::new(-0.5, 0.5, 0.0), 0.5),
        (Vec3::new(0.5, 0.5, 0.0), 0.0),
        (Vec3::new(-0.5, -0.5, 0.0), 0.0),
        (Vec3::new(0.5, -0.5, 0.0), 0.5),
    ] {
        let m = shaded(&scene, p).unwrap();
        assert_eq!(m.transmission, Vec3::splat(want), "{p}");
    }
}

#[test]
fn color_0_alpha_multiplies_the_opacity_under_mask_and_blend_only() {
    // Alpha 0 on the quad's left edge, 1 on its right: under MASK (cutoff 0.5) its left
    // half is a hole; OPAQUE ignores alpha.
    for (mode, hole) in [("MASK", true), ("OPAQUE", false)] {
        let mut doc = Doc::default();
        let (p, uv, i) = quad(&mut doc);
        let c = doc.floats(
            &[
                1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0,
            ],
            "VEC4",
        );
        let json = doc.json(&format!(
            r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p},"TEXCOORD_0":{uv},"COLOR_0":{c}}},"indices":{i},"material":0}}]}}],
            "materials":[{{"alphaMode":"{mode}","doubleSided":true}}],{SCENE}"#
        ));
        let parsed = parse(&json).unwrap();
        assert!(parsed.warnings.is_empty(), "{:?}", parsed.warnings);
        let scene = parsed.builder.build().unwrap();
        for x in [-0.9f32, -0.2] {
            let seen = shaded(&scene, Vec3::new(x, 0.3, 0.0)).is_some();
            assert_eq!(seen, !hole, "{mode} at x {x}");
        }
        for x in [0.2f32, 0.9] {
            assert!(
                shaded(&scene, Vec3::new(x, 0.3, 0.0)).is_some(),
                "{mode} at x {x}"
            );
        }
    }
}
