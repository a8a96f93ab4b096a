//! Small glTF files written here, one per feature the sample models lack (data URIs, strips
//! and fans, sparse accessors, texture transforms, the material extensions, required
//! extensions) and per kind of bad input.

use super::{parse_bytes, parse_file, GltfOptions};
use crate::math::{Ray, Vec3};
use base64::Engine;
use std::path::Path;

/// A glTF document under construction: one buffer (a data URI), its views and accessors.
#[derive(Default)]
pub(super) struct Doc {
    buffer: Vec<u8>,
    views: Vec<String>,
    accessors: Vec<String>,
}

impl Doc {
    /// A view of `bytes` (4-byte aligned), returning its index.
    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.buffer.len().is_multiple_of(4) {
            self.buffer.push(0);
        }
        self.views.push(format!(
            r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#,
            self.buffer.len(),
            bytes.len()
        ));
        self.buffer.extend_from_slice(bytes);
        self.views.len() - 1
    }

    /// An accessor of `count` `kind` elements of component type `component` in a new view
    /// of `bytes`, with `extra` JSON members.
    pub(super) fn accessor(
        &mut self,
        bytes: &[u8],
        component: u32,
        count: usize,
        kind: &str,
        extra: &str,
    ) -> usize {
        let view = self.view(bytes);
        self.accessors.push(format!(
            r#"{{"bufferView":{view},"componentType":{component},"count":{count},"type":"{kind}"{extra}}}"#
        ));
        self.accessors.len() - 1
    }

    pub(super) fn floats(&mut self, v: &[f32], kind: &str) -> usize {
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        let per = match kind {
            "VEC2" => 2,
            "VEC3" => 3,
            _ => 4,
        };
        let extra = if kind == "VEC3" {
            // POSITION accessors must give their bounds.
            let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
            for p in v.chunks(3) {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            format!(r#","min":{lo:?},"max":{hi:?}"#)
        } else {
            String::new()
        };
        self.accessor(&bytes, 5126, v.len() / per, kind, &extra)
    }

    pub(super) fn indices(&mut self, i: &[u16]) -> usize {
        let bytes: Vec<u8> = i.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.accessor(&bytes, 5123, i.len(), "SCALAR", "")
    }

    /// The whole file: `rest` holds the other top-level members (meshes, nodes, ...).
    pub(super) fn json(&self, rest: &str) -> String {
        let data = base64::engine::general_purpose::STANDARD.encode(&self.buffer);
        format!(
            r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{data}"}}],"bufferViews":[{}],"accessors":[{}],{rest}}}"#,
            self.buffer.len(),
            self.views.join(","),
            self.accessors.join(",")
        )
    }
}

/// A 2 x 2 RGBA PNG: red top-left, green top-right, blue bottom-left, white bottom-right.
pub(super) fn quadrant_png() -> Vec<u8> {
    let texels = [
        [255, 0, 0, 255],
        [0, 255, 0, 255],
        [0, 0, 255, 255],
        [255, 255, 255, 255],
    ];
    let img = image::RgbaImage::from_fn(2, 2, |x, y| image::Rgba(texels[(y * 2 + x) as usize]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

pub(super) fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// The unit quad [-1, 1]^2 at z = 0 facing +Z, the image upright on it, and its accessors:
/// (positions, uvs, indices).
pub(super) fn quad(doc: &mut Doc) -> (usize, usize, usize) {
    let p = doc.floats(
        &[
            -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0,
        ],
        "VEC3",
    );
    let uv = doc.floats(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0], "VEC2");
    let i = doc.indices(&[0, 1, 2, 0, 2, 3]);
    (p, uv, i)
}

/// Members placing mesh 0 at the origin and a camera at z = 3 looking down -Z.
pub(super) const SCENE: &str = r#""scene":0,"scenes":[{"nodes":[0,1]}],"nodes":[{"mesh":0},{"camera":0,"translation":[0,0,3]}],"cameras":[{"type":"perspective","perspective":{"yfov":0.9,"znear":0.1}}]"#;

pub(super) fn parse(json: &str) -> crate::error::Result<crate::format::test_scene::Parsed> {
    parse_bytes(
        "t.gltf",
        json.as_bytes(),
        Path::new("."),
        &GltfOptions::default(),
    )
}

pub(super) fn build(json: &str) -> crate::scene::Scene {
    parse(json).unwrap().builder.build().unwrap()
}

/// The base colour that a ray from the camera toward `p` finds, or `None` on a miss.
fn probe(scene: &crate::scene::Scene, p: Vec3) -> Option<Vec3> {
    let eye = scene.camera.eye();
    let ray = Ray::new(eye, (p - eye).normalize());
    let hit = scene.intersect(&ray)?;
    Some(scene.diffuse_at(&ray, &hit, scene.hit_material(&hit), 0.0))
}

/// A textured quad: the material's `extra` members and the texture info's.
pub(super) fn textured_quad(material_extra: &str, texture_extra: &str) -> String {
    let mut doc = Doc::default();
    let (p, uv, i) = quad(&mut doc);
    doc.json(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p},"TEXCOORD_0":{uv}}},"indices":{i},"material":0}}]}}],
        "materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0{texture_extra}}}}}{material_extra}}}],
        "textures":[{{"source":0,"sampler":0}}],"samplers":[{{"magFilter":9728}}],
        "images":[{{"uri":"{}"}}],{SCENE}"#,
        data_uri("image/png", &quadrant_png())
    ))
}

const RED: Vec3 = Vec3::new(1.0, 0.0, 0.0);
const GREEN: Vec3 = Vec3::new(0.0, 1.0, 0.0);
const BLUE: Vec3 = Vec3::new(0.0, 0.0, 1.0);

#[test]
fn data_uris_carry_buffers_and_images_and_the_image_stands_upright() {
    let scene = build(&textured_quad("", ""));
    // Quadrant centres read their texel exactly (bilinear between texel centres).
    assert_eq!(probe(&scene, Vec3::new(-0.5, 0.5, 0.0)), Some(RED));
    assert_eq!(probe(&scene, Vec3::new(0.5, 0.5, 0.0)), Some(GREEN));
    assert_eq!(probe(&scene, Vec3::new(-0.5, -0.5, 0.0)), Some(BLUE));
    assert_eq!(probe(&scene, Vec3::new(0.5, -0.5, 0.0)), Some(Vec3::ONE));
}

#[test]
fn texture_transforms_offset_and_rotate_the_lookup() {
    // Half a period along u: the left half reads the right half's texels.
    let json = textured_quad(
        "",
        r#","extensions":{"KHR_texture_transform":{"offset":[0.5,0]}}"#,
    );
    let scene = build(&json);
    assert_eq!(probe(&scene, Vec3::new(-0.5, 0.5, 0.0)), Some(GREEN));
    assert_eq!(probe(&scene, Vec3::new(0.5, -0.5, 0.0)), Some(BLUE));
    // A quarter turn about the image's top-left corner with the offset that brings it back
    // into [0, 1]: t = (v, 1 - u) reads, at the quad's top-left (t0 = (0.25, 0.25)), the
    // texel at (0.25, 0.75): blue.
    let json = textured_quad(
        "",
        r#","extensions":{"KHR_texture_transform":{"rotation":1.5707964,"offset":[0,1]}}"#,
    );
    let scene = build(&json);
    let c = probe(&scene, Vec3::new(-0.5, 0.5, 0.0)).unwrap();
    assert!((c - BLUE).length() < 1e-3, "{c}");
    let c = probe(&scene, Vec3::new(0.5, 0.5, 0.0)).unwrap();
    assert!((c - RED).length() < 1e-3, "{c}");
}

#[test]
fn strips_and_fans_draw_every_triangle_front_face_forward() {
    let mut doc = Doc::default();
    // A strip over the quad's corners (-1,-1), (1,-1), (-1,1), (1,1) and a fan about its
    // centre.
    let strip = doc.floats(
        &[
            -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, -1.0, 1.0, 0.0, 1.0, 1.0, 0.0,
        ],
        "VEC3",
    );
    let mut fan = vec![0.0, 0.0, 0.0];
    for k in 0..=6 {
        let a = std::f32::consts::TAU * k as f32 / 6.0;
        fan.extend([3.0 + a.cos(), a.sin(), 0.0]);
    }
    fan[0] = 3.0;
    let fan = doc.floats(&fan, "VEC3");
    // One-sided: a triangle wound backwards would be culled.
    let json = doc.json(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{strip}}},"mode":5,"material":0}},{{"attributes":{{"POSITION":{fan}}},"mode":6,"material":0}}]}}],
        "materials":[{{"doubleSided":false}}],
        "scene":0,"scenes":[{{"nodes":[0,1]}}],"nodes":[{{"mesh":0}},{{"camera":0,"translation":[1,0,6]}}],
        "cameras":[{{"type":"perspective","perspective":{{"yfov":0.9,"znear":0.1}}}}]"#
    ));
    let scene = build(&json);
    for p in [
        (-0.5, -0.5),
        (0.5, 0.5),
        (3.5, 0.2),
        (2.5, -0.2),
        (3.0, 0.8),
        (3.0, -0.8),
    ] {
        assert!(
            probe(&scene, Vec3::new(p.0, p.1, 0.0)).is_some(),
            "{p:?} is drawn"
        );
    }
    assert!(probe(&scene, Vec3::new(1.5, 0.9, 0.0)).is_none());
}

#[test]
fn sparse_accessors_replace_the_elements_they_name() {
    let mut doc = Doc::default();
    let (p, _, i) = quad(&mut doc);
    // Vertex 2 (the top-right corner) moved to (2, 2, 0).
    let si = doc.view(&2u16.to_le_bytes());
    let sv = doc.view(&[2f32, 2.0, 0.0].map(f32::to_le_bytes).concat());
    let positions = doc.accessors[p].clone();
    doc.accessors[p] = positions.replace(
        r#""min""#,
        &format!(r#""sparse":{{"count":1,"indices":{{"bufferView":{si},"componentType":5123}},"values":{{"bufferView":{sv}}}}},"min""#),
    ).replace("[1.0, 1.0, 0.0]", "[2.0, 2.0, 0.0]");
    let json = doc.json(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}],{SCENE}"#
    ));
    let scene = build(&json);
    assert!(
        probe(&scene, Vec3::new(1.4, 1.4, 0.0)).is_some(),
        "the moved corner"
    );
    assert!(probe(&scene, Vec3::new(-0.5, -0.5, 0.0)).is_some());
}

#[test]
fn material_extensions_set_emission_transmission_and_ior() {
    let mut doc = Doc::default();
    let (p, _, i) = quad(&mut doc);
    let json = doc.json(&format!(
        r#""extensionsUsed":["KHR_materials_emissive_strength","KHR_materials_transmission","KHR_materials_ior","EXT_unknown_thing"],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i},"material":0}}]}}],
        "materials":[{{"emissiveFactor":[1,0.5,0],"alphaMode":"MASK","alphaCutoff":0.3,
          "pbrMetallicRoughness":{{"baseColorFactor":[0.2,0.4,0.6,0.8],"metallicFactor":0.25,"roughnessFactor":0.75}},
          "extensions":{{"KHR_materials_emissive_strength":{{"emissiveStrength":4}},
            "KHR_materials_transmission":{{"transmissionFactor":0.8}},"KHR_materials_ior":{{"ior":1.33}}}}}}],{SCENE}"#
    ));
    let parsed = parse(&json).unwrap();
    let unknown: Vec<_> = parsed
        .warnings
        .iter()
        .filter(|w| w.message.contains("EXT_unknown_thing"))
        .collect();
    assert_eq!(unknown.len(), 1, "{:?}", parsed.warnings);
    assert!(
        unknown[0].to_string().starts_with("t.gltf: warning:"),
        "{}",
        unknown[0]
    );
    let m = *parsed.builder.material_at(0).unwrap();
    assert_eq!(m.brdf, crate::material::BrdfKind::Pbr);
    assert_eq!(m.emission, Vec3::new(4.0, 2.0, 0.0));
    assert_eq!(m.diffuse, Vec3::new(0.2, 0.4, 0.6));
    assert_eq!((m.metallic, m.roughness, m.opacity), (0.25, 0.75, 0.8));
    assert_eq!(m.alpha_mode, crate::material::AlphaMode::Mask(0.3));
    assert_eq!((m.transmission, m.ior), (Vec3::splat(0.8), 1.33));
    assert!(!m.double_sided, "glTF's default is one-sided");
    // The emissive quad lights the scene: no sky is added, and it is an area light.
    let scene = parsed.builder.build().unwrap();
    assert_eq!(scene.emitters.len(), 2);
}

#[test]
fn a_file_without_camera_or_lights_is_framed_from_the_front_under_a_sky() {
    let mut doc = Doc::default();
    let (p, _, i) = quad(&mut doc);
    let json = doc.json(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}],"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"translation":[5,0,0]}}]"#
    ));
    let scene = build(&json);
    assert!(scene.environment.is_some());
    assert_eq!((scene.settings.width, scene.settings.height), (640, 480));
    let eye = scene.camera.eye();
    assert!(
        (eye.x - 5.0).abs() < 1e-5 && eye.y.abs() < 1e-5 && eye.z > 1.0,
        "{eye}"
    );
    assert!(probe(&scene, Vec3::new(5.0, 0.0, 0.0)).is_some());
}

/// The error of `json`, which must name the file and contain each of `needles`.
fn refused(json: &str, needles: &[&str]) {
    let Err(e) = parse(json) else {
        panic!("accepted: {json}");
    };
    let e = e.to_string();
    assert!(e.starts_with("t.gltf: "), "{e}");
    for n in needles {
        assert!(e.contains(n), "{e:?} lacks {n:?}");
    }
}

#[test]
fn bad_documents_are_refused_naming_the_file_and_the_json_path() {
    refused("{\"asset\": {\"version\": \"2.0\"", &["malformed JSON"]);
    refused("not json at all", &["malformed JSON"]);
    refused(
        r#"{"asset":{"version":"2.0"},"extensionsRequired":["KHR_draco_mesh_compression","EXT_meshopt_compression","KHR_texture_transform"]}"#,
        &[
            "extensionsRequired",
            "KHR_draco_mesh_compression, EXT_meshopt_compression",
        ],
    );
    refused(r#"{"asset":{"version":"2.0"}}"#, &["no scene"]);
    // What the crate's accessors would unwrap (found by the fuzz suite).
    refused(
        r#"{"asset":{"version":"2.0"},"images":[{"bufferView":0}]}"#,
        &["images[0]", "mimeType"],
    );
    refused(
        r#"{"asset":{"version":"2.0"},"images":[{}]}"#,
        &["images[0]", "neither"],
    );
    refused(
        r#"{"asset":{"version":"2.0"},"cameras":[{"type":"orthographic"}]}"#,
        &["cameras[0]", "projection"],
    );
    // A dangling index: the crate's validation names the path.
    refused(
        r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[3]}]}"#,
        &["invalid glTF", "scenes[0].nodes[0]"],
    );
    let mut doc = Doc::default();
    let (p, _, i) = quad(&mut doc);
    let mesh = format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}]"#
    );
    // A view past its buffer.
    let json = doc.json(&format!("{mesh},{SCENE}")).replacen(
        r#""byteLength":48}"#,
        r#""byteLength":4800}"#,
        1,
    );
    refused(&json, &["bufferViews[0]", "past the end"]);
    // An accessor past its view, and an absurd count.
    for count in ["5", "4000000000"] {
        let json = doc.json(&format!("{mesh},{SCENE}")).replacen(
            r#""count":4"#,
            &format!(r#""count":{count}"#),
            1,
        );
        refused(
            &json,
            &["meshes[0].primitives[0].attributes.POSITION (accessors[0])"],
        );
    }
    // Indices out of range, and of the wrong type.
    let mut bad = Doc::default();
    let (p2, _, _) = quad(&mut bad);
    let i2 = bad.indices(&[0, 1, 9]);
    refused(
        &bad.json(&format!(r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p2}}},"indices":{i2}}}]}}],{SCENE}"#)),
        &["meshes[0].primitives[0].indices", "index 9"],
    );
    refused(
        &bad.json(&format!(r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p2}}},"indices":{p2}}}]}}],{SCENE}"#)),
        &["indices (accessors[0])", "SCALAR"],
    );
    // Node graphs that are not trees.
    refused(
        &doc.json(&format!(r#"{mesh},"scenes":[{{"nodes":[0]}}],"nodes":[{{"children":[1]}},{{"children":[0],"mesh":0}}]"#)),
        &["nodes[0]", "reached twice"],
    );
    refused(
        &doc.json(&format!(r#"{mesh},"scenes":[{{"nodes":[0,1]}}],"nodes":[{{"children":[2]}},{{"children":[2]}},{{"mesh":0}}]"#)),
        &["nodes[2]", "two parents"],
    );
    // A buffer shorter than it says.
    let json = doc.json(&format!("{mesh},{SCENE}"));
    let json = json.replacen(
        &format!(r#""byteLength":{}"#, doc.buffer.len()),
        r#""byteLength":100000"#,
        1,
    );
    refused(&json, &["buffers[0]", "truncated"]);
}

#[test]
fn missing_files_and_truncated_binaries_are_refused() {
    let dir = std::env::temp_dir().join(format!("penumbra-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut doc = Doc::default();
    let (p, uv, i) = quad(&mut doc);
    let json = doc.json(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p},"TEXCOORD_0":{uv}}},"indices":{i},"material":0}}]}}],
        "materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}}}}],
        "textures":[{{"source":0}}],"images":[{{"uri":"absent%20image.png"}}],{SCENE}"#
    ));
    let path = dir.join("missing-image.gltf");
    std::fs::write(&path, &json).unwrap();
    let e = parse_file(&path, &GltfOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("missing-image.gltf")
            && e.contains("images[0]")
            && e.contains("absent image.png"),
        "{e}"
    );
    let path = dir.join("missing-buffer.gltf");
    std::fs::write(
        &path,
        r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"nothing.bin"}],"scenes":[{"nodes":[]}]}"#,
    )
    .unwrap();
    let e = parse_file(&path, &GltfOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("missing-buffer.gltf: buffers[0]") && e.contains("nothing.bin"),
        "{e}"
    );
    // A GLB cut short: every length from the header on is refused, none panics.
    let glb = glb(&textured_quad("", ""));
    for cut in [0, 11, 12, 19, 20, 40, glb.len() / 2, glb.len() - 1] {
        let e = parse_bytes("t.glb", &glb[..cut], &dir, &GltfOptions::default());
        assert!(e.is_err(), "{cut} bytes of {}", glb.len());
    }
    assert!(parse_bytes("t.glb", &glb, &dir, &GltfOptions::default()).is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `json` as a binary glTF (its data URIs left in place).
fn glb(json: &str) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + j.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out
}

#[test]
fn punctual_lights_are_placed_by_their_nodes() {
    let mut doc = Doc::default();
    let (p, _, i) = quad(&mut doc);
    let json = doc.json(&format!(
        r#""extensionsUsed":["KHR_lights_punctual"],
        "extensions":{{"KHR_lights_punctual":{{"lights":[
          {{"type":"point","intensity":20,"color":[1,0.5,0.25],"range":10}},
          {{"type":"spot","intensity":5,"spot":{{"innerConeAngle":0.2,"outerConeAngle":0.6}}}},
          {{"type":"directional","intensity":3}}]}}}},
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}],
        "scenes":[{{"nodes":[0,1,2,3]}}],
        "nodes":[{{"mesh":0}},
          {{"translation":[1,2,3],"extensions":{{"KHR_lights_punctual":{{"light":0}}}}}},
          {{"translation":[0,0,4],"rotation":[0.7071068,0,0,0.7071068],"extensions":{{"KHR_lights_punctual":{{"light":1}}}}}},
          {{"rotation":[-0.7071068,0,0,0.7071068],"extensions":{{"KHR_lights_punctual":{{"light":2}}}}}}]"#
    ));
    let parsed = parse(&json).unwrap();
    assert!(parsed.warnings.iter().any(|w| w.message.contains("range")));
    let scene = parsed.builder.build().unwrap();
    assert!(scene.environment.is_none(), "punctual lights: no sky");
    let near = |a: Vec3, b: Vec3| (a - b).length() < 1e-5;
    use crate::light::Light;
    let [Light::Point {
        position,
        color,
        attenuation,
    }, Light::Spot {
        position: sp,
        direction,
        color: sc,
        cos_inner,
        cos_outer,
        ..
    }, Light::Directional {
        direction: dd,
        color: dc,
    }] = scene.lights[..]
    else {
        panic!("{:?}", scene.lights);
    };
    assert!(near(position, Vec3::new(1.0, 2.0, 3.0)));
    assert!(near(color, Vec3::new(20.0, 10.0, 5.0)));
    assert_eq!(attenuation, Vec3::Z, "inverse square");
    // A quarter turn about +X takes the spot's -Z to +Y.
    assert!(near(sp, Vec3::new(0.0, 0.0, 4.0)));
    assert!(near(direction, Vec3::Y), "{direction}");
    assert!(near(sc, Vec3::splat(5.0)));
    assert!((cos_inner - 0.2f32.cos()).abs() < 1e-6 && (cos_outer - 0.6f32.cos()).abs() < 1e-6);
    // A quarter turn about -X takes -Z to -Y: the light shines down, so it lies up.
    assert!(near(dd, Vec3::Y), "{dd}");
    assert!(near(dc, Vec3::splat(3.0)));
}

#[test]
fn a_specular_factor_of_zero_on_a_non_metal_is_lambertian() {
    let mut doc = Doc::default();
    let (p, _, i) = quad(&mut doc);
    let json = |metallic: f32, specular: f32| {
        doc.json(&format!(
            r#""extensionsUsed":["KHR_materials_specular"],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i},"material":0}}]}}],
            "materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[0.5,0.25,0.125,1],"metallicFactor":{metallic}}},
              "extensions":{{"KHR_materials_specular":{{"specularFactor":{specular}}}}}}}],{SCENE}"#
        ))
    };
    let parsed = parse(&json(0.0, 0.0)).unwrap();
    let m = *parsed.builder.material_at(0).unwrap();
    assert!(m.is_lambertian(), "{m:?}");
    assert_eq!(m.diffuse, Vec3::new(0.5, 0.25, 0.125));
    for (metallic, specular) in [(0.5, 0.0), (0.0, 0.5)] {
        let parsed = parse(&json(metallic, specular)).unwrap();
        let m = *parsed.builder.material_at(0).unwrap();
        assert_eq!(m.brdf, crate::material::BrdfKind::Pbr);
        assert!(parsed
            .warnings
            .iter()
            .any(|w| w.message.contains("KHR_materials_specular")));
    }
}
