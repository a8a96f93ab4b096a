//! `render --aov`: bad names refused before anything is written, PNG side files with their
//! stated mappings, one EXR with every AOV's channels read back.

mod common;

use common::{bin, TempDir};
use penumbra::film::exr_channels::{ChannelImage, ChannelSamples};

/// A sphere of radius 1 filling the middle of a 16x12 image, seen from +z.
const SPHERE: &str = "size 16 12\ncamera 0 0 3 0 0 0 0 1 0 45\nintegrator pathtracer\nspp 2\n\
                      maxdepth 1\ndiffuse 0.25 0.5 1\nsphere 0 0 0 1\n";

/// `penumbra render s.test -o OUT --aov AOVS -q` in `dir` (the scene written there).
fn render(dir: &TempDir, out: &str, aovs: &str) -> std::process::Output {
    let scene = dir.file("s.test", SPHERE);
    bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(dir.path(out))
        .args(["--aov", aovs, "-q"])
        .output()
        .unwrap()
}

#[test]
fn unknown_aov_names_are_refused_before_anything_is_written() {
    let dir = TempDir::new("aov-bad");
    let out = render(&dir, "o.png", "albedo,colour");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unknown AOV `colour` (known: albedo, normal, depth, position, object"),
        "{err}"
    );
    assert_eq!(dir.entries(), ["s.test"], "nothing written");
}

#[test]
fn png_output_gets_one_file_per_aov_mapped_as_stated() {
    let dir = TempDir::new("aov-png");
    let out = render(&dir, "o.png", "albedo,normal,depth,object");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        dir.entries(),
        [
            "o.albedo.png",
            "o.depth.png",
            "o.normal.png",
            "o.object.png",
            "o.png",
            "s.test"
        ]
    );
    let png = |name: &str| image::open(dir.path(name)).unwrap().to_rgb8();
    // Pixel (8, 6), half a pixel off the axis, sees the sphere's front, which faces the
    // camera: a normal near (0, 0, 1), mapped near (128, 128, 255).
    let centre = |name: &str| png(name).get_pixel(8, 6).0;
    let n = centre("o.normal.png");
    assert!(
        n[0].abs_diff(128) <= 16 && n[1].abs_diff(128) <= 16 && n[2] >= 250,
        "{n:?}"
    );
    // Albedo as the beauty is encoded (the scene's gamma is 1 here).
    assert_eq!(centre("o.albedo.png"), [64, 128, 255]);
    // Depth: the nearest point is the darkest, misses are white.
    let depth = png("o.depth.png");
    assert_eq!(depth.get_pixel(0, 0).0, [255; 3]);
    assert!(depth.get_pixel(8, 6).0[0] < 255);
    // Ids: a miss is black, the sphere a colour of its own.
    let ids = png("o.object.png");
    assert_eq!(ids.get_pixel(0, 0).0, [0; 3]);
    assert_ne!(ids.get_pixel(8, 6).0, [0; 3]);
}

#[test]
fn exr_output_holds_the_beauty_and_every_aov_as_channels() {
    let dir = TempDir::new("aov-exr");
    let all = "albedo,normal,depth,position,object,material,primitive,samples,variance";
    let out = render(&dir, "o.exr", all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(dir.entries(), ["o.exr", "s.test"], "one file");
    let img = ChannelImage::read_exr(&dir.path("o.exr")).unwrap();
    let mut names: Vec<&str> = img.channels.iter().map(|c| c.name.as_str()).collect();
    names.sort();
    let mut want = vec![
        "R",
        "G",
        "B",
        "albedo.R",
        "albedo.G",
        "albedo.B",
        "normal.X",
        "normal.Y",
        "normal.Z",
        "depth.Z",
        "position.X",
        "position.Y",
        "position.Z",
        "object.id",
        "material.id",
        "primitive.id",
        "samples.N",
        "variance.R",
        "variance.G",
        "variance.B",
    ];
    want.sort();
    assert_eq!(names, want);
    let f32s = |name: &str| match &img.channel(name).unwrap().samples {
        ChannelSamples::F32(v) => v.clone(),
        ChannelSamples::U32(_) => panic!("{name} is a float channel"),
    };
    let u32s = |name: &str| match &img.channel(name).unwrap().samples {
        ChannelSamples::U32(v) => v.clone(),
        ChannelSamples::F32(_) => panic!("{name} is a UINT channel"),
    };
    let (centre, corner) = (6 * 16 + 8, 0);
    // The sphere's front is 2 from the camera (a little more half a pixel off the axis); its
    // normal there faces the camera.
    let depth = f32s("depth.Z");
    assert!((depth[centre] - 2.0).abs() < 0.03, "{}", depth[centre]);
    assert_eq!(depth[corner], f32::INFINITY);
    assert!(f32s("normal.Z")[centre] > 0.99);
    assert_eq!(f32s("albedo.B")[centre], 1.0);
    assert_eq!(u32s("object.id")[centre], 0);
    assert_eq!(u32s("object.id")[corner], u32::MAX);
    assert!(u32s("samples.N").iter().all(|&n| n == 2));
}
