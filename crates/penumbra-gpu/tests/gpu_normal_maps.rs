//! The GPU backend's normal and bump maps against the CPU's, by block means: the frame from
//! dp/du and dp/dv (a `.test` quad, a sphere), from the mesh's MikkTSpace tangents (an OBJ
//! with normals and texture coordinates, mirrored by its instance), with changes to the
//! uploaded scene that the comparison must catch.

mod support;
#[path = "support/textures.rs"]
mod texture_support;

use penumbra::Scene;
use penumbra_gpu::textures::{map_flag, map_slot};
use std::path::Path;
use support::*;
use texture_support::*;

/// A tangent-space normal map (linear): normals tilted along +u by +-0.5 in stripes four
/// texels wide and along +v by 0.3 everywhere, so that a wrong tangent or bitangent sign
/// shows; and a height map of rings.
fn write_maps(dir: &Path) {
    let mut normals = Vec::new();
    let mut heights = Vec::new();
    for y in 0..16u32 {
        for x in 0..16u32 {
            let tx = if (x / 4) % 2 == 0 { 0.5 } else { -0.5 };
            let n = glam::Vec3::new(tx, 0.3, 1.0).normalize();
            normals.extend(
                n.to_array()
                    .map(|c| ((c * 0.5 + 0.5) * 255.0).round() as u8),
            );
            let r = ((x as f32 - 7.5).powi(2) + (y as f32 - 7.5).powi(2)).sqrt();
            heights.push((127.5 + 127.5 * (r * 1.3).sin()) as u8);
        }
    }
    write_png8(&dir.join("normals.png"), 16, 16, 3, normals);
    write_png8(&dir.join("heights.png"), 16, 16, 1, heights);
    // A quad with curved vertex normals and texture coordinates: MikkTSpace tangents.
    let obj = "v -0.6 -0.6 0\nv 0.6 -0.6 0\nv 0.6 0.6 0\nv -0.6 0.6 0\n\
               vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
               vn -0.2 -0.2 1\nvn 0.2 -0.2 1\nvn 0.2 0.2 1\nvn -0.2 0.2 1\n\
               f 1/1/1 2/2/2 3/3/3\nf 1/1/1 3/3/3 4/4/4\n";
    std::fs::write(dir.join("quad.obj"), obj).unwrap();
}

fn normal_map_scene(dir: &Path) -> Scene {
    write_maps(dir);
    let d = dir.display();
    let text = format!(
        "size 32 32\nintegrator pathtracer\nnexteventestimation mis\nmaxdepth 2\n\
        camera 0 0.3 4 0 0 0 0 1 0 45\ndirectional -1 0.6 0.7 2.5 2.5 2.5\n\
        envcolor 0.05 0.05 0.05\n\
        texture normals {d}/normals.png linear\ntexture heights {d}/heights.png linear\n\
        diffuse 0.8 0.8 0.8\nnormalmap normals\n\
        vertextex -1.7 -0.3 0 0 0\nvertextex -0.5 -0.3 0 1 0\nvertextex -0.5 0.9 0 1 1\n\
        vertextex -1.7 0.9 0 0 1\ntritex 0 1 2\ntritex 0 2 3\n\
        pushTransform\ntranslate 0.8 0.5 0\nscale -1 1 1\nmesh {d}/quad.obj\npopTransform\n\
        normalmap none\nbumpmap heights 0.3\nsphere 0 -0.8 0.3 0.55\n"
    );
    load_text("normal-maps", &text, 32, 32)
}

#[test]
fn normal_and_bump_maps_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let dir = scratch("normal-maps");
    let scene = normal_map_scene(&dir);
    assert!(
        scene.meshes.iter().any(|m| !m.mesh.tangents.is_empty()),
        "the OBJ quad has MikkTSpace tangents"
    );
    let (spp, seeds, block) = (16, 12, 8);
    let (bias, cpu) = compare_on(&gpu, "normal maps", &scene, (spp, seeds, block));
    assert!(
        bias < 0.15,
        "normal maps: the comparison is too weak ({bias})"
    );
    let mutations: [(&str, &Mutate); 2] = [
        ("normal and bump maps ignored", &|d| {
            edit_maps(d, |w| {
                w[map_slot::FLAGS] &= !(map_flag::NORMAL_MAP | map_flag::BUMP_MAP)
            })
        }),
        ("the bump scale doubled", &|d| {
            edit_maps(d, |w| {
                let s = f32::from_bits(w[map_slot::BUMP_SCALE]);
                w[map_slot::BUMP_SCALE] = (2.0 * s).to_bits();
            })
        }),
    ];
    assert_caught(&gpu, &scene, (spp, 8, block), &cpu, &mutations);
    let _ = std::fs::remove_dir_all(&dir);
}
