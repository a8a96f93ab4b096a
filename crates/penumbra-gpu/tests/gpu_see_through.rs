//! The GPU backend's rays through surfaces against the CPU's: cut-outs, stochastic opacity
//! and one-sided surfaces (scene/transparency.rs), with changes to the uploaded scene that
//! the comparison must catch.

mod support;
#[path = "support/textures.rs"]
mod texture_support;

use penumbra::Scene;
use penumbra_gpu::textures::map_slot;
use std::path::Path;
use support::*;
use texture_support::*;

/// A cut-out (alpha 0 or 1 in checks) and a partly opaque quad (alpha rising across it,
/// stochastic) before a sphere, over a floor their shadows fall on: camera, bounce and shadow
/// rays pass them.
fn see_through_scene(dir: &Path) -> Scene {
    let mut rgba = Vec::new();
    for y in 0..8u32 {
        for x in 0..8u32 {
            let a = if (x / 2 + y / 2) % 2 == 0 { 255 } else { 0 };
            rgba.extend([220, (x * 30) as u8, 40, a]);
        }
    }
    write_png8(&dir.join("holes.png"), 8, 8, 4, rgba.clone());
    for (k, texel) in rgba.chunks_mut(4).enumerate() {
        texel[3] = (k % 8 * 32) as u8;
    }
    write_png8(&dir.join("veil.png"), 8, 8, 4, rgba);
    let quad = |x: f32, first: u32| {
        format!(
            "vertextex {x} -1 -0.5 0 0\nvertextex {} -1 0.5 1 0\nvertextex {} 0.6 0.5 1 1\n\
             vertextex {x} 0.6 -0.5 0 1\ntritex {first} {} {}\ntritex {first} {} {}\n",
            x + 1.1,
            x + 1.1,
            first + 1,
            first + 2,
            first + 2,
            first + 3
        )
    };
    let text = format!(
        "size 32 32\nintegrator pathtracer\nnexteventestimation mis\nmaxdepth 2\n\
         camera 0 0.8 4 0 -0.2 0 0 1 0 40\ndirectional 0.4 1 0.8 2 2 2\nenvcolor 0.2 0.2 0.25\n\
         texture holes holes.png\ntexture veil veil.png\ndiffuse 0.8 0.8 0.8\n\
         vertextex -4 -1 -4 0 0\nvertextex 4 -1 -4 1 0\nvertextex 4 -1 4 1 1\n\
         vertextex -4 -1 4 0 1\ntritex 0 2 1\ntritex 0 3 2\ndiffuse 0.2 0.3 0.9\n\
         sphere 0 -0.3 -1.5 0.7\ndiffuse 1 1 1\ndiffusemap holes\nalphamap holes\n{}\
         diffusemap veil\nalphamap veil blend\n{}",
        quad(-1.2, 4),
        quad(0.1, 8)
    );
    let path = dir.join("see_through.test");
    std::fs::write(&path, text).unwrap();
    load(&path, 32, 32)
}

#[test]
fn cut_outs_and_partial_opacity_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let dir = scratch("see-through");
    let scene = see_through_scene(&dir);
    let (spp, seeds, block) = (16, 16, 8);
    let (bias, cpu) = compare_on(&gpu, "see-through", &scene, (spp, seeds, block));
    assert!(
        bias < 0.15,
        "see-through: the comparison is too weak ({bias})"
    );
    let mutations: [(&str, &Mutate); 2] = [
        ("every surface opaque", &|d| {
            edit_header(d, |h| h.see_through = 0)
        }),
        ("opacity read from red", &|d| {
            edit_maps(d, |w| {
                if w[map_slot::ALPHA] != penumbra_gpu::layout::NONE {
                    w[map_slot::ALPHA] &= 0xff_ffff;
                }
            })
        }),
    ];
    assert_caught(&gpu, &scene, (spp, 8, block), &cpu, &mutations);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two one-sided glTF quads over a floor, lit from above: the one facing up is seen and lets
/// the floor's shadow rays through its back; the one facing down is not seen (the camera is
/// above it) and casts its shadow.
fn one_sided_scene(dir: &Path) -> Scene {
    let mut bin: Vec<u8> = [
        -1.0f32, 0.0, -1.0, 1.0, 0.0, -1.0, 1.0, 0.0, 1.0, -1.0, 0.0, 1.0,
    ]
    .iter()
    .flat_map(|v| v.to_le_bytes())
    .collect();
    bin.extend(
        [0u16, 2, 1, 0, 3, 2, 0, 1, 2, 0, 2, 3]
            .iter()
            .flat_map(|v| v.to_le_bytes()),
    );
    std::fs::write(dir.join("quads.bin"), &bin).unwrap();
    let gltf = format!(
        r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":{},"uri":"quads.bin"}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},
            {{"buffer":0,"byteOffset":48,"byteLength":12}},{{"buffer":0,"byteOffset":60,"byteLength":12}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3",
            "min":[-1,0,-1],"max":[1,0,1]}},{{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}},
            {{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1,"material":0}}]}},
            {{"primitives":[{{"attributes":{{"POSITION":0}},"indices":2,"material":0}}]}}],
        "materials":[{{"doubleSided":false,"pbrMetallicRoughness":{{"baseColorFactor":[0.9,0.3,0.2,1],
            "metallicFactor":0}}}}],
        "nodes":[{{"mesh":0,"translation":[-0.9,0,0],"scale":[0.7,1,0.7]}},
            {{"mesh":1,"translation":[0.9,0,0],"scale":[0.7,1,0.7]}}],"scene":0,"scenes":[{{"nodes":[0,1]}}]}}"#,
        bin.len()
    );
    std::fs::write(dir.join("quads.gltf"), gltf).unwrap();
    let text = format!(
        "size 32 32\nintegrator pathtracer\nnexteventestimation on\nmaxdepth 2\n\
        camera 0 4 2.5 0 0 0 0 1 0 45\ndirectional 0.2 1 0.3 2 2 2\nenvcolor 0.1 0.1 0.1\n\
        diffuse 0.7 0.7 0.7\nmaxverts 4\nvertex -3 -1 -3\nvertex 3 -1 -3\nvertex 3 -1 3\n\
        vertex -3 -1 3\ntri 0 2 1\ntri 0 3 2\ngltf {}\n",
        dir.join("quads.gltf").display()
    );
    load_text("one-sided", &text, 32, 32)
}

#[test]
fn one_sided_surfaces_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let dir = scratch("one-sided");
    let scene = one_sided_scene(&dir);
    assert!(scene.materials.iter().any(|m| !m.double_sided));
    let (spp, seeds, block) = (16, 12, 8);
    let (bias, cpu) = compare_on(&gpu, "one-sided", &scene, (spp, seeds, block));
    assert!(
        bias < 0.15,
        "one-sided: the comparison is too weak ({bias})"
    );
    let both_sides: [(&str, &Mutate); 1] = [("both sides seen", &|d| {
        edit_maps(d, |w| w[map_slot::DOUBLE_SIDED] = 1)
    })];
    assert_caught(&gpu, &scene, (spp, 8, block), &cpu, &both_sides);
    let _ = std::fs::remove_dir_all(&dir);
}
