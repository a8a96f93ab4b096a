//! Lights read from pbrt-v4 files against pbrt-v4's definitions: spots' smoothstep falloff
//! and `power` normalisation, two-sided area lights.

use super::*;
use crate::light::{Light, SpotFalloff};
use crate::math::Vec3;
use crate::scene::Scene;

fn build(world: &str) -> (Scene, Vec<Warning>) {
    let text = format!(
        "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 45\n\
         Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 12\nWorldBegin\n{world}"
    );
    let parsed = parse_str("t.pbrt", &text, Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    let warnings = parsed.warnings.clone();
    (parsed.builder.build().unwrap(), warnings)
}

/// pbrt-v4's spot intensity `I smoothstep(cos theta; cos end, cos start)` (its
/// `SpotLight::I`, with `SmoothStep(x, a, b)` = 3 t^2 - 2 t^3 of t = (x - a) / (b - a)
/// clamped to [0, 1]), over the squared distance.
fn pbrt_spot(i: f64, cone: f64, delta: f64, cos_theta: f64, d2: f64) -> f64 {
    let (end, start) = (cone.to_radians().cos(), (cone - delta).to_radians().cos());
    let t = ((cos_theta - end) / (start - end)).clamp(0.0, 1.0);
    i * t * t * (3.0 - 2.0 * t) / d2
}

#[test]
fn spots_fade_by_pbrt_v4_s_smoothstep() {
    // A spot 2 above the origin pointing down, cone 40 degrees, delta 15: points of the
    // plane y = 0 at 0, 20, 27, 30, 33, 39 and 45 degrees from its axis.
    let (scene, warnings) = build(
        "LightSource \"spot\" \"rgb I\" [2 2 2] \"point3 from\" [0 2 0] \"point3 to\" [0 0 0] \
         \"float coneangle\" 40 \"float conedeltaangle\" 15\n",
    );
    assert!(
        warnings.iter().all(|w| !w.message.contains("cone")),
        "{warnings:?}"
    );
    let light = scene.lights[0];
    assert!(matches!(
        light,
        Light::Spot {
            falloff: SpotFalloff::Smoothstep,
            ..
        }
    ));
    for theta in [0.0f64, 20.0, 27.0, 30.0, 33.0, 39.0, 45.0] {
        let x = 2.0 * theta.to_radians().tan();
        let d2 = 4.0 + x * x;
        let want = pbrt_spot(2.0, 40.0, 15.0, theta.to_radians().cos(), d2);
        let got = light
            .incident(Vec3::new(x as f32, 0.0, 0.0))
            .map_or(0.0, |inc| inc.light.x as f64);
        assert!(
            (got - want).abs() <= 1e-5 * want + 1e-7,
            "{theta}: {got} vs {want}"
        );
        // Strictly inside the band the smoothstep differs from glTF's t^2.
        if (25.5..39.5).contains(&theta) {
            let (end, start) = (40f64.to_radians().cos(), 25f64.to_radians().cos());
            let t = (theta.to_radians().cos() - end) / (start - end);
            assert!((got - 2.0 * t * t / d2).abs() > 1e-3 * want, "{theta}");
        }
    }
}

#[test]
fn a_spot_s_power_sets_its_intensity_as_pbrt_v4_s_does() {
    // pbrt-v4: scale *= power / k_e, k_e = 2 pi ((1 - cos start) + (cos start - cos end) / 2),
    // the integral of the smoothstep falloff over the sphere; the rgb multiplies it.
    let (scene, _) = build(
        "LightSource \"spot\" \"rgb I\" [1 0.5 0.25] \"float power\" 10 \
         \"float coneangle\" 50 \"float conedeltaangle\" 10 \"point3 from\" [0 3 0] \
         \"point3 to\" [0 0 0]\n",
    );
    let (end, start) = (50f64.to_radians().cos(), 40f64.to_radians().cos());
    let k_e = 2.0 * std::f64::consts::PI * ((1.0 - start) + (start - end) / 2.0);
    let on_axis = scene.lights[0].incident(Vec3::ZERO).unwrap().light;
    let want = Vec3::new(1.0, 0.5, 0.25) * (10.0 / k_e / 9.0) as f32;
    assert!(
        (on_axis - want).length() < 1e-5 * want.length(),
        "{on_axis} vs {want}"
    );
}

#[test]
fn twosided_area_lights_emit_from_both_sides() {
    // The quad at y = 3 faces up (pbrt's winding); its back faces the origin below.
    let quad = "Shape \"trianglemesh\" \"point3 P\" [-1 3 -1  -1 3 1  1 3 1  1 3 -1] \
                \"integer indices\" [0 1 2 0 2 3]\n";
    for two_sided in [false, true] {
        let (scene, warnings) = build(&format!(
            "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [3 3 3] \"bool twosided\" \
             {two_sided}\n{quad}AttributeEnd\n{quad}"
        ));
        // The second quad, after the block, does not emit.
        assert!(
            warnings.iter().all(|w| !w.message.contains("twosided")),
            "{warnings:?}"
        );
        assert_eq!(scene.emitters.len(), 2, "the first quad's two triangles");
        for (i, e) in scene.emitters.iter().enumerate() {
            assert_eq!(e.two_sided, two_sided);
            assert!(e.normal.y > 0.99);
            let q = Vec3::new(0.0, 3.0, 0.0);
            let down = scene.emitted_toward(i, q, e.normal, -Vec3::Y);
            let up = scene.emitted_toward(i, q, e.normal, Vec3::Y);
            assert_eq!(up, Vec3::splat(3.0));
            assert_eq!(down, if two_sided { up } else { Vec3::ZERO });
        }
    }
}
