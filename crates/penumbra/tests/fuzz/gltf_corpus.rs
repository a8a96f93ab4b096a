//! The glTF seeds: small binary sample models as they are, small `.gltf` sample models with
//! their buffers inlined as data URIs (so every seed is self-contained), and a built-in
//! document that exercises what the samples lack (strips, sparse accessors, the material
//! extensions, lights, cameras).

use super::*;
use base64::Engine;

/// A triangle strip and a sparse accessor, a textured material with the extensions
/// penumbra reads, a point light and an orthographic camera, in one self-contained file.
pub(super) fn builtin() -> Vec<u8> {
    // Four positions, four uvs and two sparse-value floats, then one sparse index.
    let floats: [f32; 15] = [
        -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, -1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 2.0, 2.0, 0.0,
    ];
    let uvs: [f32; 8] = [0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0];
    let mut bytes: Vec<u8> = floats
        .iter()
        .chain(&uvs)
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bytes.extend_from_slice(&[3, 0, 0, 0]);
    let data = base64::engine::general_purpose::STANDARD.encode(&bytes);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_lights_punctual","KHR_texture_transform","KHR_materials_emissive_strength"],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{data}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":12}},{{"buffer":0,"byteOffset":60,"byteLength":32}},{{"buffer":0,"byteOffset":92,"byteLength":4}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[2,2,0],
  "sparse":{{"count":1,"indices":{{"bufferView":3,"componentType":5121}},"values":{{"bufferView":1}}}}}},
  {{"bufferView":2,"componentType":5126,"count":4,"type":"VEC2"}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_0":1}},"mode":5,"material":0}}]}}],
"materials":[{{"doubleSided":false,"alphaMode":"BLEND","emissiveFactor":[0.1,0.2,0.3],
  "extensions":{{"KHR_materials_emissive_strength":{{"emissiveStrength":2}}}},
  "pbrMetallicRoughness":{{"baseColorFactor":[1,0.5,0.2,0.7],"metallicFactor":0.5}}}}],
"extensions":{{"KHR_lights_punctual":{{"lights":[{{"type":"point","intensity":3,"color":[1,1,1]}},{{"type":"spot","spot":{{"innerConeAngle":0.2,"outerConeAngle":0.5}}}}]}}}},
"scene":0,"scenes":[{{"nodes":[0,1,2,3]}}],
"nodes":[{{"mesh":0,"rotation":[0,0,0.3826834,0.9238795]}},{{"camera":0,"translation":[0,0,4]}},
  {{"extensions":{{"KHR_lights_punctual":{{"light":0}}}},"translation":[0,2,2]}},{{"extensions":{{"KHR_lights_punctual":{{"light":1}}}},"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,3,1]}}],
"cameras":[{{"type":"orthographic","orthographic":{{"xmag":2,"ymag":1.5,"znear":0.1,"zfar":100}}}},{{"type":"perspective","perspective":{{"yfov":0.8,"znear":0.1}}}}]}}"#,
        bytes.len()
    )
    .into_bytes()
}

/// The seeds, given `shared` to find the sample models.
pub(super) fn seeds(shared: impl Fn(&str) -> Option<PathBuf>) -> Vec<Vec<u8>> {
    let mut out = vec![builtin()];
    for rel in [
        "Box/glTF-Binary/Box.glb",
        "BoxTextured/glTF-Binary/BoxTextured.glb",
        "EmissiveStrengthTest/glTF-Binary/EmissiveStrengthTest.glb",
        "TextureCoordinateTest/glTF-Binary/TextureCoordinateTest.glb",
    ] {
        out.extend(shared(&format!("models/gltf/{rel}")).and_then(|p| std::fs::read(p).ok()));
    }
    for (rel, bin) in [
        ("Box/glTF/Box.gltf", "Box0.bin"),
        ("Cameras/glTF/Cameras.gltf", "simpleSquare.bin"),
        (
            "TextureCoordinateTest/glTF/TextureCoordinateTest.gltf",
            "TextureCoordinateTest.bin",
        ),
    ] {
        let Some(path) = shared(&format!("models/gltf/{rel}")) else {
            continue;
        };
        let (Ok(json), Ok(data)) = (
            std::fs::read_to_string(&path),
            std::fs::read(path.with_file_name(bin)),
        ) else {
            continue;
        };
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(data)
        );
        out.push(
            json.replace(&format!("\"{bin}\""), &format!("\"{uri}\""))
                .into_bytes(),
        );
    }
    out
}

/// Tokens the mutator swaps in.
pub(super) const GLTF_WORDS: &[&str] = &[
    "\"bufferView\"",
    "\"byteOffset\"",
    "\"byteLength\"",
    "\"byteStride\"",
    "\"count\"",
    "\"componentType\"",
    "5120",
    "5121",
    "5123",
    "5125",
    "5126",
    "\"VEC2\"",
    "\"VEC3\"",
    "\"VEC4\"",
    "\"SCALAR\"",
    "\"MAT4\"",
    "\"normalized\":true",
    "\"sparse\"",
    "\"indices\"",
    "\"mode\"",
    "\"children\"",
    "\"matrix\"",
    "\"rotation\"",
    "\"scale\"",
    "\"mesh\"",
    "\"camera\"",
    "\"material\"",
    "\"doubleSided\"",
    "\"alphaMode\"",
    "\"MASK\"",
    "\"BLEND\"",
    "\"alphaCutoff\"",
    "\"extensionsRequired\"",
    "\"KHR_draco_mesh_compression\"",
    "\"KHR_texture_transform\"",
    "\"uri\"",
    "\"data:,\"",
    "\"missing.bin\"",
    "[",
    "]",
    "{",
    "}",
    ",",
    "null",
    "-1",
    "0",
    "1e39",
    "4294967295",
];
