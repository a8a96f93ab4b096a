//! What the texture tests share: scratch folders, PNGs written in code, and changes to the
//! uploaded scene that a comparison must catch. Each test file uses some of them.
#![allow(dead_code)]

use penumbra::{Image, Scene};
use penumbra_gpu::scene::SceneData;
use penumbra_gpu::textures::TexturingHeader;
use penumbra_gpu::Gpu;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::support::{assert_same_in_expectation, ALPHA};

/// A scratch directory of this test's own.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("penumbra-gpu-tex-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A PNG of `channels` 8-bit channels a texel.
pub fn write_png8(path: &Path, w: u32, h: u32, channels: usize, data: Vec<u8>) {
    let colour = [
        image::ExtendedColorType::L8,
        image::ExtendedColorType::La8,
        image::ExtendedColorType::Rgb8,
        image::ExtendedColorType::Rgba8,
    ][channels - 1];
    image::save_buffer(path, &data, w, h, colour).unwrap();
}

/// A change to the uploaded scene that the comparison must catch.
pub type Mutate = dyn Fn(&mut SceneData);

/// `seeds` GPU renders of `scene` at `spp`, from its data changed by `mutate`.
pub fn gpu_renders(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    spp: u32,
    seeds: u64,
    mutate: &Mutate,
) -> Vec<Image> {
    (0..seeds)
        .map(|s| {
            let mut data = penumbra_gpu::prepare(scene).unwrap();
            mutate(&mut data);
            let options = penumbra::RenderOptions {
                spp: Some(spp),
                seed: s,
                ..penumbra::RenderOptions::default()
            };
            penumbra_gpu::render(gpu, scene, data, &options, &|_, _| {})
                .unwrap()
                .0
                .beauty
        })
        .collect()
}

/// Asserts that GPU renders of `scene` under each mutation ((spp, seeds, block) as given)
/// differ from the CPU renders `cpu` by the block comparison.
pub fn assert_caught(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    (spp, seeds, block): (u32, u64, u32),
    cpu: &[Image],
    mutations: &[(&str, &Mutate)],
) {
    for &(what, mutate) in mutations {
        assert_differ(
            what,
            &gpu_renders(gpu, scene, spp, seeds, mutate),
            cpu,
            block,
        );
    }
}

/// Asserts that `wrong`, GPU renders of a changed scene, differ from the CPU renders `cpu`
/// by the block comparison.
pub fn assert_differ(what: &str, wrong: &[Image], cpu: &[Image], block: u32) {
    let caught = std::panic::catch_unwind(|| {
        assert_same_in_expectation(what, wrong, cpu, block, ALPHA, 0.25)
    })
    .is_err();
    assert!(caught, "the comparison missed {what}");
}

const HEADER_WORDS: usize = std::mem::size_of::<TexturingHeader>() / 4;

pub fn header(words: &[u32]) -> TexturingHeader {
    bytemuck::pod_read_unaligned(bytemuck::cast_slice(&words[..HEADER_WORDS]))
}

/// Changes the texturing header by `f`.
pub fn edit_header(data: &mut SceneData, f: impl Fn(&mut TexturingHeader)) {
    let mut h = header(&data.texturing.words);
    f(&mut h);
    data.texturing.words[..HEADER_WORDS].copy_from_slice(bytemuck::cast_slice(&[h]));
}

/// Changes every material's map words ([`penumbra_gpu::textures::MAP_WORDS`] each) by `f`.
pub fn edit_maps(data: &mut SceneData, f: impl Fn(&mut [u32])) {
    let n = penumbra_gpu::textures::MAP_WORDS;
    let at = header(&data.texturing.words).maps_at as usize;
    for m in 0..data.materials.len() {
        f(&mut data.texturing.words[at + m * n..at + (m + 1) * n]);
    }
}
