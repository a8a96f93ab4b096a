//! COLOR_0, TANGENT and the normal texture's transform, on small files written here: vertex
//! colours multiply the base colour; a normal map's frame follows the file's tangents and
//! their bitangent sign, through mirroring nodes and instances; `KHR_texture_transform` moves
//! the normal texture's lookup.

use super::tests::{build, data_uri, quad, Doc, SCENE};
use crate::math::{Ray, Vec3};
use crate::scene::Scene;

/// A 1-high RGBA PNG of `texels`, left to right.
pub(super) fn texel_png(texels: &[[u8; 3]]) -> Vec<u8> {
    let img = image::RgbaImage::from_fn(texels.len() as u32, 1, |x, _| {
        let [r, g, b] = texels[x as usize];
        image::Rgba([r, g, b, 255])
    });
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

/// The camera's ray toward `p`, and the base colour and shading normal it finds there, by
/// [`Scene::shade`]; the base colour by [`Scene::diffuse_at`] (the lanes' lookup) too.
fn look(scene: &Scene, p: Vec3) -> (Vec3, Vec3, Vec3) {
    let eye = scene.camera.eye();
    let ray = Ray::new(eye, (p - eye).normalize());
    let hit = scene.intersect(&ray).expect("the probe hits the surface");
    let mut si = scene.surface(&ray, &hit);
    let m = scene.shade(&ray, &hit, &mut si, 0.0);
    let lanes = scene.diffuse_at(&ray, &hit, scene.hit_material(&hit), 0.0);
    (m.diffuse, lanes, si.ns)
}

fn near(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() < tol
}

/// The unit quad with `color` as its COLOR_0 accessor (made by `make`) and a base colour
/// factor `factor`.
fn colored_quad(factor: [f32; 4], make: impl FnOnce(&mut Doc) -> usize) -> Scene {
    let mut doc = Doc::default();
    let (p, _, i) = quad(&mut doc);
    let c = make(&mut doc);
    build(&doc.json(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p},"COLOR_0":{c}}},"indices":{i},"material":0}}]}}],
        "materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":{factor:?}}}}}],{SCENE}"#
    )))
}

#[test]
fn vertex_colours_multiply_the_base_colour() {
    // Normalized unsigned bytes, RGBA: (1, 128/255, 64/255) times the factor 0.5.
    let scene = colored_quad([0.5, 0.5, 0.5, 1.0], |doc| {
        let texel = [255u8, 128, 64, 255].repeat(4);
        doc.accessor(&texel, 5121, 4, "VEC4", r#","normalized":true"#)
    });
    let expect = Vec3::new(0.5, 0.5 * 128.0 / 255.0, 0.5 * 64.0 / 255.0);
    let (shaded, lanes, _) = look(&scene, Vec3::new(0.3, -0.2, 0.0));
    assert!(near(shaded, expect, 1e-6), "{shaded}");
    assert!(near(lanes, expect, 1e-6), "{lanes}");
    // Float RGB, different per corner: at (0, -0.5) the first triangle's barycentrics are
    // (0.5, 0.25, 0.25) over corners red, green, blue.
    let scene = colored_quad([1.0; 4], |doc| {
        let rgb = [
            1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
        ];
        let bytes: Vec<u8> = rgb.iter().flat_map(|x| x.to_le_bytes()).collect();
        doc.accessor(&bytes, 5126, 4, "VEC3", "")
    });
    let (shaded, lanes, _) = look(&scene, Vec3::new(0.0, -0.5, 0.0));
    let expect = Vec3::new(0.5, 0.25, 0.25);
    assert!(near(shaded, expect, 1e-3), "{shaded}");
    assert!(near(lanes, expect, 1e-3), "{lanes}");
}

/// The unit quad, normal-mapped by one `texel`, with the TANGENT `tangent` at every corner
/// (none if `None`), placed by `nodes` (the members of the scene's node list and the nodes,
/// the camera's node included).
fn normal_mapped(texel: [u8; 3], tangent: Option<[f32; 4]>, nodes: &str) -> Scene {
    build(&normal_mapped_json(&[texel], tangent, "", nodes))
}

/// The file of [`normal_mapped`], with several texels and `extra` members of the normal
/// texture.
fn normal_mapped_json(
    texels: &[[u8; 3]],
    tangent: Option<[f32; 4]>,
    extra: &str,
    nodes: &str,
) -> String {
    let mut doc = Doc::default();
    let (p, uv, i) = quad(&mut doc);
    let tangent = tangent.map_or(String::new(), |t| {
        format!(r#","TANGENT":{}"#, doc.floats(&t.repeat(4), "VEC4"))
    });
    let png = texel_png(texels);
    doc.json(&format!(
        r#""meshes":[{{"primitives":[{{"attributes":{{"POSITION":{p},"TEXCOORD_0":{uv}{tangent}}},"indices":{i},"material":0}}]}}],
        "materials":[{{"normalTexture":{{"index":0{extra}}}}}],
        "textures":[{{"source":0}}],"images":[{{"uri":"{}"}}],{nodes}"#,
        data_uri("image/png", &png)
    ))
}

/// Texels whose normal leans (almost wholly) along the tangent and along the bitangent.
const ALONG_TANGENT: [u8; 3] = [255, 128, 128];
const ALONG_BITANGENT: [u8; 3] = [128, 255, 128];

fn leans(scene: &Scene, p: Vec3, direction: Vec3) {
    let (_, _, ns) = look(scene, p);
    assert!(
        ns.dot(direction) > 0.99,
        "normal {ns}, expected about {direction}"
    );
}

#[test]
fn normal_maps_follow_the_files_tangents_and_their_sign() {
    let at = Vec3::new(0.2, 0.3, 0.0);
    // Without TANGENT: the tangent runs along +u, which is +x on this quad.
    leans(&normal_mapped(ALONG_TANGENT, None, SCENE), at, Vec3::X);
    // With one along +y, the normal follows it.
    let along_y = Some([0.0, 1.0, 0.0, 1.0]);
    leans(&normal_mapped(ALONG_TANGENT, along_y, SCENE), at, Vec3::Y);
    // The bitangent is w (n x t): +y for w = 1, -y for w = -1.
    let x_plus = Some([1.0, 0.0, 0.0, 1.0]);
    let x_minus = Some([1.0, 0.0, 0.0, -1.0]);
    leans(&normal_mapped(ALONG_BITANGENT, x_plus, SCENE), at, Vec3::Y);
    leans(
        &normal_mapped(ALONG_BITANGENT, x_minus, SCENE),
        at,
        -Vec3::Y,
    );
}

#[test]
fn tangents_follow_mirroring_nodes_and_instances() {
    let t = Some([1.0, 0.0, 0.0, 1.0]);
    let camera = r#"{"camera":0,"translation":[0,0,3]}"#;
    let cameras = r#""cameras":[{"type":"perspective","perspective":{"yfov":0.9,"znear":0.1}}]"#;
    // Placed once, mirrored in x (merged into the world's triangles at build): the tangent
    // turns to -x and the bitangent stays +y, as the mirrored texture shows them.
    let once = format!(
        r#""scene":0,"scenes":[{{"nodes":[0,1]}}],"nodes":[{{"mesh":0,"scale":[-1,1,1]}},{camera}],{cameras}"#
    );
    let at = Vec3::new(0.2, 0.3, 0.0);
    leans(&normal_mapped(ALONG_TANGENT, t, &once), at, -Vec3::X);
    leans(&normal_mapped(ALONG_BITANGENT, t, &once), at, Vec3::Y);
    // Placed twice (an instance each), one of them mirrored.
    let twice = format!(
        r#""scene":0,"scenes":[{{"nodes":[0,1,2]}}],"nodes":[{{"mesh":0,"translation":[-1,0,0],"scale":[-0.5,0.5,0.5]}},{{"mesh":0,"translation":[1,0,0],"scale":[0.5,0.5,0.5]}},{camera}],{cameras}"#
    );
    let (left, right) = (Vec3::new(-0.9, 0.2, 0.0), Vec3::new(1.1, 0.2, 0.0));
    let scene = normal_mapped(ALONG_TANGENT, t, &twice);
    leans(&scene, left, -Vec3::X);
    leans(&scene, right, Vec3::X);
    let scene = normal_mapped(ALONG_BITANGENT, t, &twice);
    leans(&scene, left, Vec3::Y);
    leans(&scene, right, Vec3::Y);
}

#[test]
fn the_normal_textures_transform_moves_its_lookup() {
    // Left texel leans along +tangent (+x), right texel along -x; x = -0.5 reads the left
    // texel's centre (u = 0.25), and half a period of offset reads the right one.
    let texels = [ALONG_TANGENT, [0, 128, 128]];
    let at = Vec3::new(-0.5, 0.2, 0.0);
    leans(
        &build(&normal_mapped_json(&texels, None, "", SCENE)),
        at,
        Vec3::X,
    );
    let shifted = r#","extensions":{"KHR_texture_transform":{"offset":[0.5,0]}}"#;
    let scene = build(&normal_mapped_json(&texels, None, shifted, SCENE));
    leans(&scene, at, -Vec3::X);
    let bad = r#","extensions":{"KHR_texture_transform":{"offset":"half"}}"#;
    let e = super::tests::parse(&normal_mapped_json(&texels, None, bad, SCENE))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("materials[0].normalTexture.extensions.KHR_texture_transform.offset"),
        "{e}"
    );
}
