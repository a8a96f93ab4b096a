//! Every file a scene reads is recorded on the loaded scene (what `penumbra view` watches):
//! the scene file, meshes and their MTL libraries, textures (those of MTL files too, and a
//! texture named but missing), environment maps, glTF files with their buffers and images,
//! and pbrt scenes (the file itself, its includes and PLY meshes, and the `.test` file placing
//! it with `pbrt`).

use penumbra::film::{Image, ImageFormat, OutputFile};
use penumbra::format::overrides::Overrides;
use penumbra::format::scene_file;
use penumbra::format::test_scene::ParseOptions;
use penumbra::math::Vec3;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-files-read-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("sub")).unwrap();
    d
}

fn write_png(path: &Path) {
    let image = Image {
        width: 2,
        height: 2,
        pixels: vec![Vec3::splat(0.5); 4],
    };
    OutputFile::create(path)
        .unwrap()
        .write_image(&image, ImageFormat::Png, 2.2)
        .unwrap();
}

fn write_exr(path: &Path) {
    let image = Image {
        width: 4,
        height: 2,
        pixels: vec![Vec3::ONE; 8],
    };
    OutputFile::create(path)
        .unwrap()
        .write_image(&image, ImageFormat::Exr, 1.0)
        .unwrap();
}

/// The files a scene file's load records, as canonical paths (a missing one as given).
fn recorded(path: &Path) -> BTreeSet<PathBuf> {
    let loaded = scene_file::load(path, ParseOptions::default(), &Overrides::default(), |_| {})
        .unwrap_or_else(|e| panic!("{e}"));
    canonical(loaded.files.iter().map(PathBuf::as_path))
}

fn canonical<'a>(paths: impl IntoIterator<Item = &'a Path>) -> BTreeSet<PathBuf> {
    paths
        .into_iter()
        .map(|p| p.canonicalize().unwrap_or_else(|_| p.to_path_buf()))
        .collect()
}

const PLY_QUAD: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n\
    property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n\
    end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

#[test]
fn a_test_scene_records_its_meshes_libraries_textures_and_environment() {
    let dir = scratch("test");
    std::fs::write(
        dir.join("sub/quad.obj"),
        "mtllib quad.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n\
         f 1/1 2/2 3/3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("sub/quad.mtl"),
        "newmtl red\nKd 1 0 0\nmap_Kd mtl_tex.png\n",
    )
    .unwrap();
    write_png(&dir.join("sub/mtl_tex.png"));
    write_png(&dir.join("wood.png"));
    write_exr(&dir.join("sky.exr"));
    std::fs::write(dir.join("tri.ply"), PLY_QUAD).unwrap();
    let scene = dir.join("scene.test");
    std::fs::write(
        &scene,
        "size 8 8\ncamera 0 0 5 0 0 0 0 1 0 40\npoint 1 1 1 1 1 1\n\
         mesh sub/quad.obj\nmesh tri.ply\nmesh tri.ply\ntexture wood wood.png\n\
         texture later later.png\ndiffusemap wood\nsphere 0 0 0 1\nenvmap sky.exr\n",
    )
    .unwrap();
    let want = canonical(
        [
            "scene.test",
            "sub/quad.obj",
            "sub/quad.mtl",
            "sub/mtl_tex.png",
            "tri.ply",
            "wood.png",
            "later.png",
            "sky.exr",
        ]
        .map(|f| dir.join(f))
        .iter()
        .map(PathBuf::as_path),
    );
    assert_eq!(recorded(&scene), want);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_pbrt_scene_records_its_includes_meshes_and_a_test_file_placing_it() {
    let dir = scratch("pbrt");
    let main = dir.join("main.pbrt");
    std::fs::write(
        &main,
        "LookAt 0 0 -5 0 0 0 0 1 0\nCamera \"perspective\" \"float fov\" 45\n\
         Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\nWorldBegin\n\
         LightSource \"point\" \"point3 from\" [0 2 -2]\nInclude \"shapes.pbrt\"\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("shapes.pbrt"),
        "Shape \"sphere\"\nShape \"plymesh\" \"string filename\" \"tri.ply\"\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("tri.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
         property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
         0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    )
    .unwrap();
    let expected: BTreeSet<PathBuf> = ["main.pbrt", "shapes.pbrt", "tri.ply"]
        .iter()
        .map(|f| dir.join(f).canonicalize().unwrap())
        .collect();
    assert_eq!(recorded(&main), expected);
    let placing = dir.join("placing.test");
    std::fs::write(&placing, "pbrt main.pbrt\n").unwrap();
    let got = recorded(&placing);
    assert!(got.is_superset(&expected), "{got:?}");
    assert!(got.contains(&placing.canonicalize().unwrap()), "{got:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_gltf_file_records_its_buffers_and_images() {
    let dir = scratch("gltf");
    // One triangle: three float positions, then three float uvs.
    let floats: [f32; 15] = [0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 1.];
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    std::fs::write(dir.join("sub/tri.bin"), &bytes).unwrap();
    write_png(&dir.join("sub/base.png"));
    let gltf = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
        "nodes":[{"mesh":0}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"material":0}]}],
        "materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],
        "textures":[{"source":0}],"images":[{"uri":"sub/base.png"}],
        "buffers":[{"uri":"sub/tri.bin","byteLength":60}],
        "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},
                       {"buffer":0,"byteOffset":36,"byteLength":24}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
                      "min":[0,0,0],"max":[1,1,0]},
                     {"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"}]}"#;
    let file = dir.join("tri.gltf");
    std::fs::write(&file, gltf).unwrap();
    let want = canonical(
        ["tri.gltf", "sub/tri.bin", "sub/base.png"]
            .map(|f| dir.join(f))
            .iter()
            .map(PathBuf::as_path),
    );
    assert_eq!(recorded(&file), want);
    std::fs::remove_dir_all(&dir).unwrap();
}
