//! Float textures and `imagemap` `invert` against pbrt-v4's definitions
//! (`FloatImageTexture::Evaluate`: `scale v`, or `max(0, 1 - scale v)` inverted, of the
//! image's first channel; `SpectrumImageTexture::Evaluate` the same per channel;
//! `RoughnessToAlpha`: alpha = sqrt(roughness) under `remaproughness`).

use super::*;
use crate::material::{BrdfKind, Material};
use crate::math::Vec2;
use crate::scene::Scene;
use crate::texture::{Footprint, Texture};
use std::path::PathBuf;

/// The two texels' 8-bit values of the test image (left, right), grey or red.
const CODES: [u8; 2] = [64, 200];

/// A 2 x 1 PNG in a directory of its own: grey texels `CODES`, or RGB ones with `CODES` in red,
/// their halves in green and 255 in blue.
fn png(name: &str, rgb: bool) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("penumbra-pbrt-tex-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.png");
    if rgb {
        image::RgbImage::from_fn(2, 1, |x, _| {
            let c = CODES[x as usize];
            image::Rgb([c, c / 2, 255])
        })
        .save(&path)
        .unwrap();
    } else {
        image::GrayImage::from_fn(2, 1, |x, _| image::Luma([CODES[x as usize]]))
            .save(&path)
            .unwrap();
    }
    path
}

/// A scene of `defs` (statements before the shape) and one triangle of `material`.
fn scene(defs: &str, material: &str) -> (Scene, Vec<Warning>) {
    let text = format!(
        "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 45\n\
         Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\nWorldBegin\n{defs}\n\
         Material {material}\nShape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0] \
         \"integer indices\" [0 1 2] \"point2 uv\" [0 0  1 0  0 1]\n"
    );
    let parsed = parse_str("t.pbrt", &text, Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    let warnings = parsed.warnings.clone();
    (parsed.builder.build().unwrap(), warnings)
}

fn material(s: &Scene) -> &Material {
    &s.materials[s.objects[0].material as usize]
}

/// The texture bound to the material's roughness.
fn roughness_map(s: &Scene) -> &Texture {
    let slot = material(s).maps.roughness.expect("a roughness map");
    assert_eq!(slot.channel, 0);
    &s.textures[slot.texture as usize]
}

/// Texel `i`'s centre of a 2 x 1 image, read unfiltered.
fn at_texel(t: &Texture, i: usize) -> crate::math::Vec4 {
    t.eval(Vec2::new((i as f32 + 0.5) / 2.0, 0.5), Footprint::POINT)
}

/// The linear value of `CODES[i]` (the images are read with `encoding` linear).
fn linear(i: usize) -> f64 {
    CODES[i] as f64 / 255.0
}

/// 16-bit storage of a derived image, and the 8-bit source.
const STORED: f64 = 1.0 / 65535.0;

#[test]
fn a_float_imagemap_drives_a_conductor_s_roughness_remapped_texel_by_texel() {
    let p = png("conductor", false);
    for (extra, remap) in [("", true), ("\"bool remaproughness\" false", false)] {
        let defs = format!(
            "Texture \"r\" \"float\" \"imagemap\" \"string filename\" \"{}\" \
             \"string encoding\" \"linear\" \"float scale\" 0.5",
            p.display()
        );
        let (s, warnings) = scene(
            &defs,
            &format!("\"conductor\" \"texture roughness\" \"r\" {extra}"),
        );
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(material(&s).brdf, BrdfKind::Pbr);
        let map = roughness_map(&s);
        for i in 0..2 {
            // pbrt's roughness scale v, its alpha, and penumbra's perceptual sqrt(alpha).
            let r = 0.5 * linear(i);
            let alpha = if remap { r.sqrt() } else { r };
            let got = at_texel(map, i).x as f64;
            assert!(
                (got - alpha.sqrt()).abs() < 2.0 * STORED,
                "{i} {remap}: {got} vs {}",
                alpha.sqrt()
            );
        }
    }
}

#[test]
fn an_inverted_float_imagemap_is_max_0_1_minus_scale_v() {
    // Scale 2: texel 0 gives 1 - 2 (64 / 255) = 0.498, texel 1 goes below 0 and is held at 0.
    let p = png("invert", false);
    let defs = format!(
        "Texture \"r\" \"float\" \"imagemap\" \"string filename\" \"{}\" \
         \"string encoding\" \"linear\" \"float scale\" 2 \"bool invert\" true",
        p.display()
    );
    let (s, warnings) = scene(
        &defs,
        "\"dielectric\" \"texture roughness\" \"r\" \"bool remaproughness\" false",
    );
    assert!(warnings.is_empty(), "{warnings:?}");
    // A textured dielectric is rough, and holds the alpha itself.
    assert_eq!(material(&s).brdf, BrdfKind::Ggx);
    let map = roughness_map(&s);
    let want = [(1.0 - 2.0 * linear(0)).max(0.0), 0.0];
    for (i, w) in want.iter().enumerate() {
        let got = at_texel(map, i).x as f64;
        assert!((got - w).abs() < 2.0 * STORED, "{i}: {got} vs {w}");
    }
    // The material's constant is the alpha of the texture's mean, max(0, 1 - 2 / 2) = 0.
    assert_eq!(material(&s).roughness, 0.0);
}

#[test]
fn an_inverted_spectrum_imagemap_inverts_each_channel() {
    let p = png("spectrum", true);
    let defs = format!(
        "Texture \"c\" \"spectrum\" \"imagemap\" \"string filename\" \"{}\" \
         \"string encoding\" \"linear\" \"bool invert\" true",
        p.display()
    );
    let (s, warnings) = scene(&defs, "\"diffuse\" \"texture reflectance\" \"c\"");
    assert!(warnings.is_empty(), "{warnings:?}");
    let slot = material(&s).maps.diffuse.expect("a diffuse map");
    let t = &s.textures[slot.texture as usize];
    for (i, code) in CODES.into_iter().enumerate() {
        let texel = [code, code / 2, 255].map(|c| 1.0 - c as f64 / 255.0);
        let got = at_texel(t, i);
        for (c, w) in texel.iter().enumerate() {
            assert!(
                (got[c] as f64 - w).abs() < 2.0 * STORED,
                "{i}.{c}: {} vs {w}",
                got[c]
            );
        }
    }
    // Not inverted, the same file reads as it is, the scale a factor.
    let (s, _) = scene(
        &defs.replace("\"bool invert\" true", "\"float scale\" 0.5"),
        "\"diffuse\" \"texture reflectance\" \"c\"",
    );
    let slot = material(&s).maps.diffuse.unwrap();
    let got = at_texel(&s.textures[slot.texture as usize], 1);
    assert!((got.x as f64 - 0.5 * linear(1)).abs() < 1e-6, "{got}");
}

#[test]
fn float_checkerboards_scales_and_mixes_fold_into_roughness_maps() {
    // A checkerboard of roughness 0.16 and 2.56 at 4 checks per unit, scaled by a constant
    // 0.25 (roughness 0.04 and 0.64: alpha 0.2 and 0.8); and a mix of constants, a constant.
    let defs = "Texture \"checks\" \"float\" \"checkerboard\" \"float uscale\" 4 \
                \"float vscale\" 4 \"float tex1\" 0.16 \"float tex2\" 2.56\n\
                Texture \"quarter\" \"float\" \"scale\" \"texture tex\" \"checks\" \
                \"float scale\" 0.25\n\
                Texture \"mixed\" \"float\" \"mix\" \"float tex1\" 0.2 \"float tex2\" 0.6 \
                \"float amount\" 0.25";
    let (s, warnings) = scene(defs, "\"coateddiffuse\" \"texture roughness\" \"quarter\"");
    assert!(
        warnings.iter().all(|w| w.message.contains("coateddiffuse")),
        "{warnings:?}"
    );
    let Texture::Checkerboard(c) = roughness_map(&s) else {
        panic!("a checkerboard");
    };
    assert_eq!(c.scale, Vec2::splat(4.0));
    // Perceptual roughness: sqrt(alpha).
    assert!((c.even.x - 0.2f32.sqrt()).abs() < 1e-6 && (c.odd.x - 0.8f32.sqrt()).abs() < 1e-6);
    let (s, _) = scene(defs, "\"conductor\" \"texture roughness\" \"mixed\"");
    assert!(material(&s).maps.roughness.is_none());
    // 0.75 0.2 + 0.25 0.6 = 0.3: alpha sqrt(0.3), perceptual its square root.
    let want = 0.3f32.sqrt().sqrt();
    assert!((material(&s).roughness - want).abs() < 1e-6);
}

#[test]
fn float_textures_where_a_constant_is_taken_give_their_mean_and_missing_ones_are_errors() {
    let defs = "Texture \"checks\" \"float\" \"checkerboard\" \"float tex1\" 0.2 \
                \"float tex2\" 0.6\n\
                MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n\
                MakeNamedMaterial \"b\" \"string type\" \"conductor\"";
    // A mix's amount of (0.2 + 0.6) / 2 = 0.4 picks the first material, warned.
    let (s, warnings) = scene(
        defs,
        "\"mix\" \"string materials\" [\"a\" \"b\"] \"texture amount\" \"checks\"",
    );
    assert_eq!(material(&s).brdf, BrdfKind::Phong);
    assert!(
        warnings
            .iter()
            .any(|w| w.message.contains("\"amount\": its mean")),
        "{warnings:?}"
    );
    let text = "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\n\
                Material \"conductor\" \"texture roughness\" \"nothing\"\n";
    let e = parse_str("t.pbrt", text, Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("t.pbrt:4") && e.contains("no float texture named \"nothing\""),
        "{e}"
    );
}
