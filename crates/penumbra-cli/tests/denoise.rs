//! `penumbra denoise` end to end: the channels it writes, the checks made before any work,
//! and the message for a missing library.

use penumbra::denoise::library::Search;
use penumbra::film::exr_channels::{ChannelImage, ChannelSamples, RGB, XYZ};
use penumbra::test_support::{skip, SkipReason};
use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{bin, stderr, TempDir};

const W: usize = 64;
const H: usize = 48;

/// A smooth truth, a noisy beauty of it (seeded), a flat albedo and normal, and two more
/// channels the command must keep: `depth.Z` and a UINT `object.id`.
fn noisy_file(d: &TempDir) -> (std::path::PathBuf, Vec<f32>, ChannelImage) {
    let truth: Vec<f32> = (0..W * H)
        .flat_map(|i| {
            let (x, y) = ((i % W) as f32 / W as f32, (i / W) as f32 / H as f32);
            [0.1 + x, 0.1 + y, 0.3]
        })
        .collect();
    let mut state = 12345u64;
    let noisy: Vec<f32> = truth
        .iter()
        .map(|&t| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (state >> 40) as f32 / (1u64 << 24) as f32;
            t * 2.0 * u // mean t, uniform noise of +-100 %
        })
        .collect();
    let mut img = ChannelImage::new(W as u32, H as u32);
    img.push_layer("", RGB, &noisy).unwrap();
    img.push_layer("albedo", RGB, &[0.5; 3 * W * H]).unwrap();
    img.push_layer("normal", XYZ, &[0.0, 0.0, 1.0].repeat(W * H))
        .unwrap();
    img.push("depth.Z", ChannelSamples::F32(vec![2.5; W * H]))
        .unwrap();
    img.push(
        "object.id",
        ChannelSamples::U32((0..(W * H) as u32).collect()),
    )
    .unwrap();
    let path = d.path("in.exr");
    std::fs::write(&path, img.to_exr().unwrap()).unwrap();
    (path, truth, img)
}

/// `penumbra denoise INPUT -o OUT`, to which a test adds flags.
fn denoise_cmd(input: &Path, out: &Path) -> Command {
    let mut cmd = bin();
    cmd.arg("denoise").arg(input).arg("-o").arg(out);
    cmd
}

fn mse(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) as f64).powi(2))
        .sum::<f64>()
        / a.len() as f64
}

#[test]
fn denoise_writes_the_beauty_raw_and_every_other_channel() {
    if let Err(not_found) = Search::from_env().find() {
        skip(SkipReason::ToolMissing, &not_found.to_string());
        return;
    }
    let d = TempDir::new("denoise-ok");
    let (input, truth, before) = noisy_file(&d);
    let out = d.path("out.exr");
    let o = denoise_cmd(&input, &out).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("with albedo and normal"),
        "{}",
        stderr(&o)
    );
    let after = ChannelImage::read_exr(&out).unwrap();
    let noisy = before.layer_interleaved("").unwrap();
    let denoised = after.layer_interleaved("").unwrap();
    let (m0, m1) = (mse(&noisy, &truth), mse(&denoised, &truth));
    assert!(m1 * 10.0 < m0, "MSE {m0} noisy, {m1} denoised");
    assert_eq!(
        after.layer_interleaved("raw").unwrap(),
        noisy,
        "raw.* is the input beauty"
    );
    for kept in ["albedo.R", "normal.Z", "depth.Z", "object.id"] {
        assert_eq!(
            after.channel(kept),
            before.channel(kept),
            "{kept} kept as it was"
        );
    }
    assert_eq!(after.channels.len(), before.channels.len() + 3);

    let png = d.path("out.png");
    let o = denoise_cmd(&input, &png)
        .args(["--no-aux", "-q"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    assert_eq!((be(16), be(20)), (W as u32, H as u32), "IHDR size");
    assert_eq!(
        d.entries(),
        ["in.exr", "out.exr", "out.png"],
        "no temporary files"
    );
}

#[test]
fn missing_layers_and_bad_files_fail_before_any_work() {
    let d = TempDir::new("denoise-bad");
    let (input, _, _) = noisy_file(&d);
    let out = d.path("out.exr");
    let run = |args: &[&str]| denoise_cmd(&input, &out).args(args).output().unwrap();
    let o = run(&["--albedo-layer", "diffuse"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("in.exr") && err.contains("diffuse.R") && err.contains("albedo.R"),
        "{err}"
    );
    let o = run(&["--normal-layer", "depth"]);
    assert!(stderr(&o).contains("no layer \"depth\""), "{}", stderr(&o));
    assert!(!out.exists(), "nothing written");

    let not_exr = d.file("bad.exr", "not an exr");
    let o = denoise_cmd(&not_exr, &out).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("bad.exr: cannot read image"),
        "{}",
        stderr(&o)
    );
    let o = denoise_cmd(&input, &input).output().unwrap();
    assert!(stderr(&o).contains("refusing to write the image over the input image"));
    let o = denoise_cmd(&input, &d.path("x.jpg")).output().unwrap();
    assert!(stderr(&o).contains("unsupported output format"));
    assert_eq!(d.entries(), ["bad.exr", "in.exr"]);
}

#[test]
fn a_missing_library_is_a_message_naming_where_it_looked() {
    let d = TempDir::new("denoise-nolib");
    let (input, _, _) = noisy_file(&d);
    let empty = d.path("no-oidn");
    std::fs::create_dir_all(&empty).unwrap();
    let out = d.path("out.exr");
    let o = denoise_cmd(&input, &out)
        .env("PENUMBRA_OIDN_DIR", &empty)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("libOpenImageDenoise.so.2") && err.contains(&empty.display().to_string()),
        "{err}"
    );
    assert!(!out.exists());
}

/// A small path-traced scene: a sphere on a floor under a quad light.
const SCENE: &str = "size 48 32\nintegrator pathtracer\nnexteventestimation on\nmaxdepth 4\n\
camera 0 0.5 4 0 0 0 0 1 0 45\nquadLight -1 2 -1 0 0 2 2 0 0 6 6 6\n\
diffuse 0.7 0.6 0.5\nsphere 0 0 0 1\nmaxverts 4\nvertex -5 -1 -5\nvertex 5 -1 -5\n\
vertex 5 -1 5\nvertex -5 -1 5\ndiffuse 0.5 0.5 0.5\ntri 0 2 1\ntri 0 3 2\n";

fn render(scene: &Path, out: &Path, args: &[&str]) -> Output {
    bin()
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(out)
        .args(["-q", "--threads", "2"])
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn render_denoise_keeps_the_raw_beauty_and_lowers_the_error() {
    if let Err(not_found) = Search::from_env().find() {
        skip(SkipReason::ToolMissing, &not_found.to_string());
        return;
    }
    let d = TempDir::new("render-denoise");
    let scene = d.file("s.test", SCENE);
    let (plain, denoised, reference) = (d.path("p.exr"), d.path("d.exr"), d.path("r.exr"));
    let o = render(&scene, &plain, &["--spp", "4", "--aov", "albedo,normal"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = render(&scene, &denoised, &["--spp", "4", "--denoise"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = render(&scene, &reference, &["--spp", "1024", "--seed", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let [p, dn, r] = [&plain, &denoised, &reference].map(|f| ChannelImage::read_exr(f).unwrap());
    // The noisy beauty, the albedo and the normal are those of the same render without
    // --denoise, bit for bit.
    assert_eq!(
        dn.layer_interleaved("raw").unwrap(),
        p.layer_interleaved("").unwrap()
    );
    for layer in ["albedo", "normal"] {
        assert_eq!(
            dn.layer_interleaved(layer).unwrap(),
            p.layer_interleaved(layer).unwrap()
        );
    }
    let truth = r.layer_interleaved("").unwrap();
    let noisy = mse(&p.layer_interleaved("").unwrap(), &truth);
    let clean = mse(&dn.layer_interleaved("").unwrap(), &truth);
    assert!(
        clean * 3.0 < noisy,
        "MSE {noisy} at 4 spp, {clean} denoised"
    );
}

#[test]
fn render_denoise_without_the_library_fails_before_rendering() {
    let d = TempDir::new("render-denoise-nolib");
    let scene = d.file("s.test", SCENE);
    let empty = d.path("no-oidn");
    std::fs::create_dir_all(&empty).unwrap();
    let out = d.path("out.png");
    let o = bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .args(["-q", "--denoise"])
        .env("PENUMBRA_OIDN_DIR", &empty)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("libOpenImageDenoise.so.2"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists(), "nothing written");
}
