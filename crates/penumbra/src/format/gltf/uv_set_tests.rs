//! Two texture-coordinate sets (TEXCOORD_0 and TEXCOORD_1) on small files written here: each
//! texture is looked up at the set it names (textureInfo `texCoord`, or
//! `KHR_texture_transform`'s override), in renders and in the probes of `Scene::shade`, the
//! lanes' `Scene::diffuse_at`, the emitters' radiance and cut-outs, each at the MIP level of
//! its own set's scale; a normal map on set 1 takes its frame (MikkTSpace tangents) from set
//! 1; a set the primitive lacks warns.

use super::tests::{build, data_uri, parse, quad, quadrant_png, Doc, SCENE};
use super::vertex_attribute_tests::texel_png;
use crate::aov::{Aov, AovSet};
use crate::math::{Ray, Vec3};
use crate::render::render_aovs;
use crate::scene::Scene;
use crate::RenderOptions;

const RED: Vec3 = Vec3::new(1.0, 0.0, 0.0);
const GREEN: Vec3 = Vec3::new(0.0, 1.0, 0.0);
const BLUE: Vec3 = Vec3::new(0.0, 0.0, 1.0);
const WHITE: Vec3 = Vec3::ONE;

/// The quadrant image's colours at the quad's quadrant centres (top left, top right, bottom
/// left, bottom right) through TEXCOORD_0, which shows it upright, and through TEXCOORD_1,
/// which mirrors it left to right.
const CENTRES: [(f32, f32); 4] = [(-0.5, 0.5), (0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)];
const UPRIGHT: [Vec3; 4] = [RED, GREEN, BLUE, WHITE];
const MIRRORED: [Vec3; 4] = [GREEN, RED, WHITE, BLUE];

/// The unit quad of [`quad`] (normals +z) with TEXCOORD_0 and, if `set1`, a TEXCOORD_1 of
/// `uv1` (glTF's v down, per corner), drawn with `material` over texture 0 (`image`).
fn quad_json(material: &str, set1: Option<[f32; 8]>, image: &[u8]) -> String {
    let mut doc = Doc::default();
    let (p, uv, i) = quad(&mut doc);
    let n = doc.floats(&[0.0, 0.0, 1.0].repeat(4), "VEC3");
    let uv1 = set1.map_or(String::new(), |uv1| {
        format!(r#","TEXCOORD_1":{}"#, doc.floats(&uv1, "VEC2"))
    });
    doc.json(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p},"NORMAL":{n},"TEXCOORD_0":{uv}{uv1}}},"indices":{i},"material":0}}]}}],
        "materials":[{material}],
        "textures":[{{"source":0}}],"images":[{{"uri":"{}"}}],{SCENE}"#,
        data_uri("image/png", image)
    ))
}

/// TEXCOORD_1 = TEXCOORD_0 mirrored in u.
const MIRRORED_UV: [f32; 8] = [1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0];

/// A dielectric base colour (metallic 0) from `base` (a texture info), an emissive
/// texture from `emissive`.
fn base_and_emissive(base: &str, emissive: &str) -> String {
    format!(
        r#"{{"pbrMetallicRoughness":{{"baseColorTexture":{base},"metallicFactor":0}},
        "emissiveTexture":{emissive},"emissiveFactor":[1,1,1]}}"#
    )
}

/// What the camera's ray toward `p` finds: the shaded material's base colour and emission,
/// the lanes' base colour, the emitter's radiance at the hit, and the shading normal.
fn look(scene: &Scene, p: Vec3) -> (Vec3, Vec3, Vec3, Vec3, Vec3) {
    look_with_cone(scene, p, 0.0)
}

/// [`look`] with a ray cone `cone_width` wide at the hit.
fn look_with_cone(scene: &Scene, p: Vec3, cone_width: f32) -> (Vec3, Vec3, Vec3, Vec3, Vec3) {
    let eye = scene.camera.eye();
    let ray = Ray::new(eye, (p - eye).normalize());
    let hit = scene.intersect(&ray).expect("the probe hits the quad");
    let mut si = scene.surface(&ray, &hit);
    let m = scene.shade(&ray, &hit, &mut si, cone_width);
    let lanes = scene.diffuse_at(&ray, &hit, scene.hit_material(&hit), cone_width);
    let radiance = si
        .emitter
        .map_or(Vec3::ZERO, |e| scene.emitter_radiance(e as usize, si.p));
    (m.diffuse, m.emission, lanes, radiance, si.ns)
}

fn near(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() < tol
}

/// Base colour on set 1 and emission on set 0, probed at the quadrant centres, where each
/// texture's texel is exact.
fn assert_base_mirrored_emission_upright(scene: &Scene) {
    for ((x, y), (mirrored, upright)) in CENTRES.into_iter().zip(MIRRORED.into_iter().zip(UPRIGHT))
    {
        let (base, emission, lanes, radiance, _) = look(scene, Vec3::new(x, y, 0.0));
        assert!(near(base, mirrored, 1e-5), "base at ({x}, {y}): {base}");
        assert!(near(lanes, mirrored, 1e-5), "lanes at ({x}, {y}): {lanes}");
        assert!(
            near(emission, upright, 1e-5),
            "emission at ({x}, {y}): {emission}"
        );
        assert!(
            near(radiance, upright, 1e-5),
            "emitter at ({x}, {y}): {radiance}"
        );
    }
}

#[test]
fn each_texture_reads_the_set_its_texture_info_names() {
    let json = quad_json(
        &base_and_emissive(r#"{"index":0,"texCoord":1}"#, r#"{"index":0}"#),
        Some(MIRRORED_UV),
        &quadrant_png(),
    );
    let parsed = parse(&json).unwrap();
    assert!(parsed.warnings.is_empty(), "{:?}", parsed.warnings);
    let mut builder = parsed.builder;
    // No sky: the beauty is the emission alone (a flat quad lights nothing of itself).
    builder.environment(None);
    builder.size(32, 32);
    let scene = builder.build().unwrap();
    assert_base_mirrored_emission_upright(&scene);
    // The render: the albedo AOV is the base colour, the beauty the emission. Quadrant
    // centres fall near pixels 10 and 21 (the quad spans 0.69 of the view's height); a
    // pixel's footprint blends in a little of the neighbouring texels.
    let options = RenderOptions {
        threads: Some(2),
        spp: Some(16),
        aovs: AovSet::of(&[Aov::Albedo]),
        ..RenderOptions::default()
    };
    let img = render_aovs(&scene, &options, &|_, _| {}, None).unwrap().0;
    let albedo = img.floats(Aov::Albedo).unwrap();
    let pixel = |x: usize, y: usize| 32 * y + x;
    let like = |v: Vec3, want: Vec3| (v - want).abs().max_element() < 0.25;
    for ((px, py), (mirrored, upright)) in [(10, 10), (21, 10), (10, 21), (21, 21)]
        .into_iter()
        .zip(MIRRORED.into_iter().zip(UPRIGHT))
    {
        let i = pixel(px, py);
        let a = Vec3::new(albedo[3 * i], albedo[3 * i + 1], albedo[3 * i + 2]);
        let b = img.beauty.pixels[i];
        assert!(like(a, mirrored), "albedo at pixel ({px}, {py}): {a}");
        assert!(like(b, upright), "beauty at pixel ({px}, {py}): {b}");
    }
}

#[test]
fn the_texture_transforms_tex_coord_overrides_the_texture_infos() {
    let transform =
        r#"{"index":0,"texCoord":0,"extensions":{"KHR_texture_transform":{"texCoord":1}}}"#;
    let json = quad_json(
        &base_and_emissive(transform, r#"{"index":0}"#),
        Some(MIRRORED_UV),
        &quadrant_png(),
    );
    let parsed = parse(&json).unwrap();
    assert!(parsed.warnings.is_empty(), "{:?}", parsed.warnings);
    assert_base_mirrored_emission_upright(&parsed.builder.build().unwrap());
    // And the other way round: the override brings the base colour back to set 0, so
    // both textures read one set.
    let back = r#"{"index":0,"texCoord":1,"extensions":{"KHR_texture_transform":{"texCoord":0}}}"#;
    let json = quad_json(
        &base_and_emissive(back, r#"{"index":0}"#),
        Some(MIRRORED_UV),
        &quadrant_png(),
    );
    let scene = build(&json);
    let (base, emission, ..) = look(&scene, Vec3::new(-0.5, 0.5, 0.0));
    assert!(
        near(base, RED, 1e-5) && near(emission, RED, 1e-5),
        "{base} {emission}"
    );
}

#[test]
fn each_set_takes_the_mip_level_of_its_own_scale() {
    // Set 1 is set 0 times 5: at the top-left quadrant's centre both read the red texel's
    // centre, but a texel of set 1 is a fifth as wide on the surface. A cone half a unit
    // wide covers a quarter of set 0's texel (level 0: red) and 2.5 of set 1's, whose
    // lookup falls to the 1 x 1 level, the image's mean (a half in every channel, linear).
    let five = [0.0, 5.0, 5.0, 5.0, 5.0, 0.0, 0.0, 0.0];
    let json = quad_json(
        &base_and_emissive(r#"{"index":0,"texCoord":1}"#, r#"{"index":0}"#),
        Some(five),
        &quadrant_png(),
    );
    let scene = build(&json);
    let at = Vec3::new(-0.5, 0.5, 0.0);
    let (base, emission, lanes, ..) = look_with_cone(&scene, at, 0.0);
    assert!(
        near(base, RED, 1e-5) && near(lanes, RED, 1e-5),
        "{base} {lanes}"
    );
    assert!(near(emission, RED, 1e-5), "{emission}");
    let (base, emission, lanes, ..) = look_with_cone(&scene, at, 0.5);
    assert!(
        near(emission, RED, 1e-5),
        "set 0 stays at level 0: {emission}"
    );
    let mean = Vec3::splat(0.5);
    assert!(near(base, mean, 0.02), "set 1 reads the mean: {base}");
    assert!(near(lanes, mean, 0.02), "the lanes too: {lanes}");
}

/// TEXCOORD_1 turned a quarter: u along +y, v (penumbra's, up) along -x.
const TURNED_UV: [f32; 8] = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0];

/// Texels whose normal leans (almost wholly) along the tangent and along the bitangent.
const ALONG_TANGENT: [u8; 3] = [255, 128, 128];
const ALONG_BITANGENT: [u8; 3] = [128, 255, 128];

/// The shading normal at a point of a quad normal-mapped by one `texel` with `normal` (the
/// material's members), TEXCOORD_1 turned a quarter; and whether the mesh got tangents.
fn normal_mapped(texel: [u8; 3], material: &str) -> (Vec3, bool) {
    let json = quad_json(material, Some(TURNED_UV), &texel_png(&[texel]));
    let parsed = parse(&json).unwrap();
    assert!(parsed.warnings.is_empty(), "{:?}", parsed.warnings);
    let scene = parsed.builder.build().unwrap();
    let (.., ns) = look(&scene, Vec3::new(0.2, 0.3, 0.0));
    let tangents = scene.meshes.iter().any(|m| !m.mesh.tangents.is_empty());
    (ns, tangents)
}

#[test]
fn a_normal_map_on_set_1_takes_its_frame_from_set_1() {
    // With the base colour on set 0, the mesh keeps both sets; the normal map's tangents
    // (MikkTSpace, from set 1) run along +y, its bitangent along -x.
    let both = |normal: &str| {
        format!(
            r#"{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}},"normalTexture":{normal}}}"#
        )
    };
    let on_set_1 = both(r#"{"index":0,"texCoord":1}"#);
    let (ns, tangents) = normal_mapped(ALONG_TANGENT, &on_set_1);
    assert!(tangents, "MikkTSpace tangents were made");
    assert!(ns.dot(Vec3::Y) > 0.99, "{ns}");
    let (ns, _) = normal_mapped(ALONG_BITANGENT, &on_set_1);
    assert!(ns.dot(-Vec3::X) > 0.99, "{ns}");
    // On set 0 the same texel leans along +x: the sets' frames differ.
    let (ns, _) = normal_mapped(ALONG_TANGENT, &both(r#"{"index":0}"#));
    assert!(ns.dot(Vec3::X) > 0.99, "{ns}");
    // The normal texture's own KHR_texture_transform may name the set (read from its JSON).
    let overridden = both(r#"{"index":0,"extensions":{"KHR_texture_transform":{"texCoord":1}}}"#);
    let (ns, _) = normal_mapped(ALONG_TANGENT, &overridden);
    assert!(ns.dot(Vec3::Y) > 0.99, "{ns}");
    // A material on set 1 alone reads it as the mesh's only set.
    let (ns, _) = normal_mapped(
        ALONG_TANGENT,
        r#"{"normalTexture":{"index":0,"texCoord":1}}"#,
    );
    assert!(ns.dot(Vec3::Y) > 0.99, "{ns}");
}

#[test]
fn the_second_set_is_kept_only_where_a_material_reads_it() {
    // Both sets in the file, every texture on set 0: the mesh keeps one.
    let json = quad_json(
        &base_and_emissive(r#"{"index":0}"#, r#"{"index":0}"#),
        Some(MIRRORED_UV),
        &quadrant_png(),
    );
    let scene = build(&json);
    assert!(scene.meshes.iter().all(|m| m.mesh.uv1_indices.is_empty()));
    // Set 1 alone: stored as the mesh's first set, no second.
    let json = quad_json(
        &base_and_emissive(r#"{"index":0,"texCoord":1}"#, r#"{"index":0,"texCoord":1}"#),
        Some(MIRRORED_UV),
        &quadrant_png(),
    );
    let scene = build(&json);
    assert!(scene.meshes.iter().all(|m| m.mesh.uv1_indices.is_empty()));
    let (base, emission, ..) = look(&scene, Vec3::new(-0.5, 0.5, 0.0));
    assert!(
        near(base, GREEN, 1e-5) && near(emission, GREEN, 1e-5),
        "{base} {emission}"
    );
}

#[test]
fn a_set_the_primitive_lacks_warns_and_leaves_its_textures_out() {
    // glTF calls the file invalid; penumbra draws it with a warning naming the set.
    let json = quad_json(
        &base_and_emissive(r#"{"index":0,"texCoord":1}"#, r#"{"index":0}"#),
        None,
        &quadrant_png(),
    );
    let parsed = parse(&json).unwrap();
    let text: Vec<String> = parsed.warnings.iter().map(|w| w.message.clone()).collect();
    assert!(
        text.iter()
            .any(|w| w.contains("meshes[0].primitives[0]") && w.contains("TEXCOORD_1")),
        "{text:?}"
    );
    let mut builder = parsed.builder;
    builder.size(8, 8);
    let scene = builder.build().unwrap();
    for ((x, y), upright) in CENTRES.into_iter().zip(UPRIGHT) {
        let (base, emission, lanes, radiance, _) = look(&scene, Vec3::new(x, y, 0.0));
        // The base colour texture is left out (its factor, white, stays); set 0's emission
        // is drawn.
        assert_eq!(base, WHITE);
        assert_eq!(lanes, WHITE);
        assert!(near(emission, upright, 1e-5), "{emission}");
        assert!(near(radiance, upright, 1e-5), "{radiance}");
    }
    let options = RenderOptions {
        threads: Some(1),
        spp: Some(1),
        ..RenderOptions::default()
    };
    let img = crate::render(&scene, &options, &|_, _| {}, None).unwrap().0;
    assert!(img.pixels.iter().all(|p| p.is_finite()));
}

#[test]
fn a_cut_out_on_set_1_cuts_where_set_1_says() {
    // Alpha 0 in the image's left half, 1 in its right; set 1 mirrors it, so under MASK the
    // quad's right half is the hole. The emissive texture keeps set 0 in use.
    let img = image::RgbaImage::from_fn(2, 1, |x, _| image::Rgba([255, 255, 255, 255 * x as u8]));
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let material = r#"{"pbrMetallicRoughness":{"baseColorTexture":{"index":0,"texCoord":1},"metallicFactor":0},
        "emissiveTexture":{"index":0},"emissiveFactor":[1,1,1],"alphaMode":"MASK"}"#;
    let json = quad_json(material, Some(MIRRORED_UV), &png.into_inner());
    let scene = build(&json);
    let eye = scene.camera.eye();
    for (x, seen) in [(-0.6f32, true), (-0.3, true), (0.3, false), (0.6, false)] {
        let p = Vec3::new(x, 0.2, 0.0);
        let hit = scene.intersect(&Ray::new(eye, (p - eye).normalize()));
        assert_eq!(hit.is_some(), seen, "at x {x}");
    }
}
