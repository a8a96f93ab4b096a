//! The GPU backend's textures against the CPU's: lookups compared one by one (every texel
//! format, wrap mode and MIP level), and textured scenes compared by block means, with
//! mutations of the uploaded data (a flipped v, a wrong wrap mode, a MIP level off by one, the
//! sRGB decoding left out) that the comparison must catch. Textures are written here as
//! small PNGs; images are tiny so that the suite stays quick on CPU Vulkan.

mod support;
#[path = "support/textures.rs"]
mod texture_support;

use penumbra::texture::Footprint;
use penumbra::Scene;
use penumbra_gpu::scene::SceneData;
use penumbra_gpu::texture_probe::{probe, TextureProbe, POINT};
use penumbra_gpu::textures::GpuTexture;
use std::path::Path;
use support::*;
use texture_support::*;

/// A PNG of grey and alpha, 16 bits a channel.
fn write_png16_grey_alpha(path: &Path, w: u32, h: u32, data: Vec<u16>) {
    let img = image::ImageBuffer::<image::LumaA<u16>, _>::from_raw(w, h, data).unwrap();
    img.save(path).unwrap();
}

/// Pseudo-random codes (a fixed LCG: the test needs no particular values, only many).
fn codes(n: usize, seed: u32) -> Vec<u32> {
    let mut x = seed.wrapping_mul(2654435761).wrapping_add(1);
    (0..n)
        .map(|_| {
            x = x.wrapping_mul(1664525).wrapping_add(1013904223);
            x >> 8
        })
        .collect()
}

/// A scene of one small triangle a material, material `i` bound to texture `names[i]`, so
/// that every texture is uploaded; `declarations` declares the textures.
fn probe_scene(dir: &Path, declarations: &str, names: &[&str]) -> Scene {
    let mut text =
        format!("size 8 8\nintegrator pathtracer\ncamera 0 0 5 0 0 0 0 1 0 45\n{declarations}");
    for (i, name) in names.iter().enumerate() {
        let x = i as f32;
        text += &format!(
            "diffusemap {name}\nvertextex {x} 0 0 0 0\nvertextex {} 0 0 1 0\nvertextex {x} 1 0 0 1\n\
             tritex {} {} {}\n",
            x + 1.0,
            3 * i,
            3 * i + 1,
            3 * i + 2
        );
    }
    let path = dir.join("probe.test");
    std::fs::write(&path, text).unwrap();
    load(&path, 8, 8)
}

#[test]
fn texture_lookups_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let dir = scratch("probe");
    // Odd and power-of-two sizes, every channel count, 8 and 16 bits, both colour spaces,
    // the three wrap modes, a uv transform (MTL -s/-o) and a checkerboard.
    let c = codes(4096, 1);
    write_png8(
        &dir.join("rgb.png"),
        5,
        3,
        3,
        c[..45].iter().map(|&v| v as u8).collect(),
    );
    write_png8(
        &dir.join("rgba.png"),
        8,
        8,
        4,
        c[..256].iter().map(|&v| v as u8).collect(),
    );
    write_png8(
        &dir.join("grey.png"),
        7,
        5,
        1,
        c[300..335].iter().map(|&v| v as u8).collect(),
    );
    write_png8(
        &dir.join("ga.png"),
        4,
        4,
        2,
        c[400..432].iter().map(|&v| v as u8).collect(),
    );
    write_png16_grey_alpha(
        &dir.join("ga16.png"),
        6,
        4,
        c[500..548].iter().map(|&v| v as u16).collect(),
    );
    let declarations = "texture rgb rgb.png srgb repeat\ntexture rgba rgba.png srgb clamp\n\
        texture grey grey.png linear mirror\ntexture ga ga.png srgb repeat\n\
        texture ga16 ga16.png linear mirror\ncheckerboard board 0.9 0.5 0.1 0.1 0.2 0.7 6 4\n";
    let names = ["rgb", "rgba", "grey", "ga", "ga16", "board"];
    let scene = probe_scene(&dir, declarations, &names);
    let data = penumbra_gpu::prepare(&scene).unwrap();
    assert_eq!(scene.textures.len(), names.len());
    // Texel centres of level 0 (sizes that are powers of two hit them exactly), then points
    // anywhere in [-2, 3]^2 over footprints from a point to wider than the image.
    let mut probes = Vec::new();
    let mut exact = Vec::new();
    for (t, _) in names.iter().enumerate() {
        for (i, j) in [(0, 0), (3, 2), (7, 7), (1, 3)] {
            let uv = [(i as f32 + 0.5) / 8.0, 1.0 - (j as f32 + 0.5) / 8.0];
            exact.push(t == 1);
            probes.push(TextureProbe {
                uv,
                log2_width: POINT,
                texture: t as u32,
            });
        }
    }
    let r = codes(6 * 400 * 3, 9);
    let unit = |k: usize| (r[k] & 0xffff) as f32 / 65536.0;
    for (t, _) in names.iter().enumerate() {
        for k in 0..400 {
            let at = 3 * (t * 400 + k);
            let uv = [unit(at) * 5.0 - 2.0, unit(at + 1) * 5.0 - 2.0];
            let log2_width = if k % 10 == 0 {
                POINT
            } else {
                unit(at + 2) * 10.0 - 8.0
            };
            exact.push(false);
            probes.push(TextureProbe {
                uv,
                log2_width,
                texture: t as u32,
            });
        }
    }
    let got = probe(&gpu, &data.texturing, &probes).unwrap();
    let mut worst = 0.0f32;
    for ((p, g), &exact) in probes.iter().zip(&got).zip(&exact) {
        let footprint = if p.log2_width == POINT {
            Footprint::POINT
        } else {
            Footprint {
                log2_uv_width: p.log2_width,
            }
        };
        let want = scene.textures[p.texture as usize]
            .eval(glam::Vec2::from_array(p.uv), footprint)
            .to_array();
        for c in 0..4 {
            let d = (g[c] - want[c]).abs();
            // The kernels do the CPU's arithmetic in its order; a driver may fuse a multiply
            // and an add, a few ulps of values at most 1.
            let tolerance = if exact { 0.0 } else { 4e-6 };
            assert!(
                d <= tolerance,
                "{} at uv {:?} footprint {}: channel {c} GPU {} CPU {}",
                names[p.texture as usize],
                p.uv,
                p.log2_width,
                g[c],
                want[c]
            );
            worst = worst.max(d);
        }
    }
    eprintln!("{} lookups: largest difference {worst:e}", probes.len());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 64 x 64 sRGB texture: red a sinusoid along u of period 16 texels (four pixels of the
/// floor's view: each MIP level damps it more, so the level a footprint picks shows in
/// blocks of two pixels; smooth, so where in a pixel a sample falls adds little noise), green rising along v and blue along u (so a flipped
/// v or a mirror taken for a repeat shows), all asymmetric.
fn write_stripes(path: &Path) {
    let mut data = Vec::new();
    for y in 0..64u32 {
        for x in 0..64u32 {
            let phase = std::f32::consts::TAU * (x as f32 + 0.5) / 16.0;
            let red = (165.0 + 85.0 * phase.sin()).round() as u32;
            data.extend([red as u8, (255 - y * 4) as u8, (x * 4) as u8]);
        }
    }
    write_png8(path, 64, 64, 3, data);
}

/// A floor filling the view from above, uv running from -0.5 to 1.5 across it at 4 texels a
/// pixel of the stripes (MIP level about 2.1 to 2.5), lit straight down by a directional light
/// of irradiance pi: a pixel's value is its texture's mean over its filter, noise only from
/// where in the pixel the samples fall.
fn stripes_scene(dir: &Path, settings: &str) -> Scene {
    write_stripes(&dir.join("stripes.png"));
    let text = format!(
        "size 32 32\nintegrator pathtracer\nnexteventestimation on\nmaxdepth 1\n{settings}\n\
         camera 0 2.587 0 0 0 0 0 0 -1 45\ndirectional 0 1 0 3.14159265 3.14159265 3.14159265\n\
         texture stripes stripes.png srgb mirror\ndiffusemap stripes\ndiffuse 1 1 1\n\
         vertextex -2 0 -2 -1.5 2.5\nvertextex 2 0 -2 2.5 2.5\nvertextex 2 0 2 2.5 -1.5\n\
         vertextex -2 0 2 -1.5 -1.5\ntritex 0 2 1\ntritex 0 3 2\n"
    );
    let path = dir.join("stripes.test");
    std::fs::write(&path, text).unwrap();
    load(&path, 32, 32)
}

/// Changes texture 0's record by `f`.
fn edit_record(data: &mut SceneData, f: impl Fn(&mut GpuTexture)) {
    let words = &mut data.texturing.words;
    let at = header(words).textures_at as usize;
    let n = std::mem::size_of::<GpuTexture>() / 4;
    let mut record: GpuTexture =
        bytemuck::pod_read_unaligned(bytemuck::cast_slice(&words[at..at + n]));
    f(&mut record);
    words[at..at + n].copy_from_slice(bytemuck::cast_slice(&[record]));
}

/// Flips v of every textured triangle's corners.
fn flip_v(data: &mut SceneData) {
    let h = header(&data.texturing.words);
    for i in 0..data.prims.len() {
        let at = data.texturing.words[h.prim_data_at as usize + i];
        if at != penumbra_gpu::layout::NONE && data.prims[i].kind == 0 {
            for k in [1, 3, 5] {
                let w = &mut data.texturing.words[at as usize + k];
                *w = (1.0 - f32::from_bits(*w)).to_bits();
            }
        }
    }
}

#[test]
fn textured_floors_match_the_cpu_and_mutations_are_caught() {
    let Some(gpu) = gpu() else { return };
    let dir = scratch("stripes");
    let (spp, seeds) = (8, 24);
    // Blocks of two pixels, where the MIP level shows; of four without MIP mapping, whose
    // full-resolution lookups vary more within a pixel.
    for (settings, block) in [("mipmap on", 2), ("mipmap off", 4)] {
        let scene = stripes_scene(&dir, settings);
        let what = format!("stripes, {settings}");
        let (bias, cpu) = compare_on(&gpu, &what, &scene, (spp, seeds, block));
        assert!(
            bias < 0.15,
            "{settings}: the comparison is too weak ({bias})"
        );
        if settings == "mipmap off" {
            continue;
        }
        let mutations: [(&str, &Mutate); 4] = [
            ("a flipped v", &flip_v),
            ("repeat for mirror", &|d| {
                edit_record(d, |r| r.wrap = [0, 0])
            }),
            ("a MIP level off by one", &|d| {
                edit_record(d, |r| r.log2_size += 1.0)
            }),
            ("no sRGB decoding", &|d| {
                edit_record(d, |r| r.tables[0] = r.tables[1])
            }),
        ];
        assert_caught(&gpu, &scene, (spp, 8, block), &cpu, &mutations);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Glossy, metal and mirror surfaces with every map the GPU has, seen directly, in a curved
/// mirror (whose curvature widens the ray cone) and after diffuse bounces (where the cone
/// spreads again at the pixel's angle): the stripes on a GGX floor with a specular map, a
/// checkerboard on a Phong sphere with a shininess map and on an ellipsoid, and a
/// metallic-roughness quad with base colour, roughness and metalness maps, mirrored by its
/// instance's transform.
fn bounces_scene(dir: &Path) -> Scene {
    write_stripes(&dir.join("stripes.png"));
    let mut params = Vec::new();
    for y in 0..16u32 {
        for x in 0..16u32 {
            params.extend([(x * 16) as u8, (y * 16) as u8, ((x + y) * 8) as u8]);
        }
    }
    write_png8(&dir.join("params.png"), 16, 16, 3, params);
    let text = "size 32 32\nintegrator pathtracer\nnexteventestimation mis\n\
        importancesampling brdf\nmaxdepth 3\ncamera 0 1.6 4.5 0 0.2 0 0 1 0 40\n\
        envcolor 0.3 0.3 0.35\ndirectional 0.3 1 0.5 2 2 1.8\n\
        texture stripes stripes.png srgb mirror\ntexture params params.png linear repeat\n\
        checkerboard board 0.9 0.6 0.2 0.1 0.2 0.6 8 4\n\
        brdf ggx\nroughness 0.3\ndiffuse 1 1 1\nspecular 0.2 0.2 0.2\ndiffusemap stripes\n\
        specularmap stripes\n\
        vertextex -3 -1 -3 -1 2\nvertextex 3 -1 -3 2 2\nvertextex 3 -1 3 2 -1\n\
        vertextex -3 -1 3 -1 -1\ntritex 0 2 1\ntritex 0 3 2\n\
        diffusemap none\nspecularmap none\n\
        brdf pbr\nmetallic 1\nroughness 0\ndiffuse 0.9 0.9 0.9\nsphere -0.9 -0.2 0 0.8\n\
        brdf phong\nmetallic 0\ndiffuse 1 1 1\nspecular 0.3 0.3 0.3\nshininess 40\n\
        diffusemap board\nshininessmap params g\nsphere 0.9 -0.4 0.6 0.6\n\
        pushTransform\ntranslate 0.2 0.9 -0.8\nscale 0.9 0.4 0.5\nsphere 0 0 0 1\npopTransform\n\
        shininessmap none\n\
        brdf pbr\ndiffusemap stripes\nroughnessmap params r\nmetallicmap params b\n\
        pushTransform\ntranslate 1.6 0.3 -1.2\nscale -1 1 1\nrotate 0 1 0 30\n\
        vertextex -0.6 -0.6 0 0 0\nvertextex 0.6 -0.6 0 1 0\nvertextex 0.6 0.6 0 1 1\n\
        vertextex -0.6 0.6 0 0 1\ntritex 4 5 6\ntritex 4 6 7\npopTransform\n";
    let path = dir.join("bounces.test");
    std::fs::write(&path, text).unwrap();
    load(&path, 32, 32)
}

#[test]
fn textures_seen_in_mirrors_and_after_bounces_match_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let dir = scratch("bounces");
    let scene = bounces_scene(&dir);
    let (spp, seeds, block) = (16, 16, 8);
    let (bias, cpu) = compare_on(&gpu, "bounces", &scene, (spp, seeds, block));
    assert!(bias < 0.1, "bounces: the comparison is too weak ({bias})");
    // The cone's width matters here: the mutations read coarser or finer levels.
    let mutations: [(&str, &Mutate); 1] = [("a MIP level off by one", &|d| {
        edit_record(d, |r| r.log2_size += 1.0)
    })];
    assert_caught(&gpu, &scene, (spp, 8, block), &cpu, &mutations);
    // The view's cone without spread (`mipmap off` for the GPU alone).
    let mut flat = bounces_scene(&dir);
    flat.settings.mipmap = false;
    flat.set_view(flat.camera, 32, 32);
    let wrong = gpu_renders(&gpu, &flat, spp, 8, &|_| {});
    assert_differ("MIP mapping off (a cone of no spread)", &wrong, &cpu, block);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_textured_example_scene_matches_the_cpu() {
    // scenes/textures.test: Keenan Crane's Spot with its own texture (5856 triangles, vertex
    // normals), a checkerboard floor, rough and smooth metal spheres under an environment map.
    let scenes = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes");
    if !Path::new(scenes).join("../../shared/models/spot").is_dir() {
        penumbra::test_support::skip(
            penumbra::test_support::SkipReason::SharedDataMissing,
            "scenes/textures.test needs ../shared/models/spot",
        );
        return;
    }
    let scene = load(&Path::new(scenes).join("textures.test"), 48, 32);
    let Some(bias) = compare("textures.test", &scene, 16, 16, 16) else {
        return;
    };
    assert!(
        bias < 0.2,
        "textures.test: the comparison is too weak ({bias})"
    );
}

#[test]
fn the_emission_map_example_matches_the_cpu() {
    // scenes/emission_map.test: a checkerboard emission map on a ceiling light, seen and
    // sampled by next event estimation with MIS.
    let Some(gpu) = gpu() else { return };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/emission_map.test");
    let scene = load(&path, 32, 24);
    let (spp, seeds, block) = (16, 12, 8);
    let (bias, cpu) = compare_on(&gpu, "emission map", &scene, (spp, seeds, block));
    assert!(
        bias < 0.15,
        "emission map: the comparison is too weak ({bias})"
    );
    let constant: [(&str, &Mutate); 1] = [("the map's mean for the map", &|d| {
        for e in &mut d.emitters {
            e.emission_map = penumbra_gpu::layout::NONE;
        }
    })];
    assert_caught(&gpu, &scene, (spp, 8, block), &cpu, &constant);
}

#[test]
fn textured_dielectrics_are_refused_by_name() {
    let dir = scratch("refused");
    let png = dir.join("t.png");
    write_png8(&png, 2, 2, 3, vec![128; 12]);
    let text = format!(
        "size 8 8\nintegrator pathtracer\ncamera 0 0 5 0 0 0 0 1 0 45\n\
         texture t {}\ndiffusemap t\ntransmission 1 1 1\n\
         vertextex 0 0 0 0 0\nvertextex 1 0 0 1 0\nvertextex 0 1 0 0 1\ntritex 0 1 2\n",
        png.display()
    );
    // Textures under the ray tracer: the flattening refuses them whatever the integrator
    // check before it lets through.
    let whitted = load_text(
        "raytracer",
        &text
            .replace("diffusemap t\ntransmission 1 1 1\n", "diffusemap t\n")
            .replace("pathtracer", "raytracer"),
        8,
        8,
    );
    match penumbra_gpu::scene::SceneData::from_scene(&whitted) {
        Err(penumbra_gpu::GpuError::Unsupported(w)) => {
            assert!(w.contains("raytracer integrator"), "{w}")
        }
        other => panic!("not refused: {:?}", other.err()),
    }
    let scene = load_text("refused", &text, 8, 8);
    match penumbra_gpu::prepare(&scene) {
        Err(penumbra_gpu::GpuError::Unsupported(w)) => assert_eq!(
            w,
            "textured dielectrics (transmission under brdf phong or ggx)"
        ),
        other => panic!("not refused: {:?}", other.err()),
    }
    let _ = std::fs::remove_dir_all(&dir);
}
