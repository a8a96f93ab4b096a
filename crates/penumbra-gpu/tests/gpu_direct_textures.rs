//! `integrator direct` on the GPU with textures against the CPU's: an image-textured floor
//! seen directly and through a glass sphere (the ray cone after refraction), a cut-out quad
//! that the camera and the shadow rays pass through its holes, and an emission-mapped panel as
//! the light, hit by no ray but sampled by every light sample; with changes to the uploaded
//! scene that the comparison must catch.

mod support;
#[path = "support/textures.rs"]
mod texture_support;

use penumbra::Scene;
use penumbra_gpu::textures::map_slot;
use std::path::Path;
use support::*;
use texture_support::*;

fn direct_scene(dir: &Path) -> Scene {
    // Red along u and green along v, so that a texture read wrongly shows.
    let mut stripes = Vec::new();
    for y in 0..32u32 {
        for x in 0..32u32 {
            let red = if (x / 4) % 2 == 0 { 230 } else { 60 };
            stripes.extend([red, (y * 8) as u8, 120]);
        }
    }
    write_png8(&dir.join("stripes.png"), 32, 32, 3, stripes);
    let mut holes = Vec::new();
    for y in 0..8u32 {
        for x in 0..8u32 {
            let a = if (x / 2 + y / 2) % 2 == 0 { 255 } else { 0 };
            holes.extend([200, 200, 200, a]);
        }
    }
    write_png8(&dir.join("holes.png"), 8, 8, 4, holes);
    let text = "size 32 32\nintegrator direct\nlightsamples 4\nmaxdepth 4\n\
        camera 0 2.4 3.4 0 0.3 0 0 1 0 45\nenvcolor 0.1 0.1 0.12\n\
        texture stripes stripes.png srgb repeat\ntexture holes holes.png\n\
        checkerboard glow 3 1.4 0.3 0.3 1 3 4 2\n\
        diffuse 1 1 1\ndiffusemap stripes\n\
        vertextex -2 0 -2 0 0\nvertextex 2 0 -2 2 0\nvertextex 2 0 2 2 2\n\
        vertextex -2 0 2 0 2\ntritex 0 2 1\ntritex 0 3 2\n\
        diffusemap holes\nalphamap holes\n\
        vertextex -1.4 0 -0.6 0 0\nvertextex 0.2 0 -0.6 1 0\nvertextex 0.2 1.4 -0.6 1 1\n\
        vertextex -1.4 1.4 -0.6 0 1\ntritex 4 5 6\ntritex 4 6 7\n\
        diffusemap none\nalphamap none\n\
        diffuse 0 0 0\nspecular 0 0 0\ntransmission 1 1 1\nior 1.5\nsphere 0.8 0.45 0.4 0.45\n\
        transmission 0 0 0\nemissionmap glow\n\
        vertextex -1.2 2.2 -0.8 0 0\nvertextex 1.2 2.2 -0.8 1 0\nvertextex 1.2 2.2 0.8 1 1\n\
        vertextex -1.2 2.2 0.8 0 1\ntritex 8 9 10\ntritex 8 10 11\nemissionmap none\n";
    let path = dir.join("direct.test");
    std::fs::write(&path, text).unwrap();
    load(&path, 32, 32)
}

#[test]
fn textures_cut_outs_and_emission_maps_under_direct_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let dir = scratch("direct-textures");
    let scene = direct_scene(&dir);
    let (spp, seeds, block) = (8, 12, 8);
    let (bias, cpu) = compare_on(&gpu, "direct, textured", &scene, (spp, seeds, block));
    assert!(
        bias < 0.15,
        "direct, textured: the comparison is too weak ({bias})"
    );
    let mutations: [(&str, &Mutate); 3] = [
        ("the emission map's mean for the map", &|d| {
            for e in &mut d.emitters {
                e.emission_map = penumbra_gpu::layout::NONE;
            }
        }),
        ("every surface opaque", &|d| {
            edit_header(d, |h| h.see_through = 0)
        }),
        ("the diffuse maps left out", &|d| {
            edit_maps(d, |w| w[map_slot::DIFFUSE] = penumbra_gpu::layout::NONE)
        }),
    ];
    assert_caught(&gpu, &scene, (spp, 6, block), &cpu, &mutations);
    let _ = std::fs::remove_dir_all(&dir);
}
