//! `render --device` and `info --adapters`: the GPU renders where an adapter is (lavapipe
//! here), refuses by name what it lacks, and `auto` falls back to the CPU with a message.

mod common;

use common::{bin, TempDir};
use penumbra::film::exr_channels::{ChannelImage, ChannelSamples};
use penumbra::test_support::{skip, SkipReason};

const SCENE: &str = "size 8 8\nintegrator pathtracer\nnexteventestimation mis\nspp 4\n\
    camera 0 0 3 0 0 0 0 1 0 45\nquadLight -1 2 -1 0 0 2 2 0 0 5 5 5\n\
    ambient 0 0 0\ndiffuse 0.5 0.5 0.5\nsphere 0 0 0 1\n";

/// Whether any adapter is found (else a logged skip, a failure under PENUMBRA_REQUIRE_GPU=1).
fn has_adapter() -> bool {
    if penumbra_gpu::list_adapters().is_empty() {
        skip(SkipReason::GpuMissing, "wgpu finds no adapter");
        return false;
    }
    true
}

#[test]
fn info_lists_the_adapters_and_what_each_device_takes() {
    let out = bin().args(["info", "--adapters"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("adapter") || text.contains("none"), "{text}");
    if has_adapter() {
        assert!(text.contains("--device gpu"), "{text}");
    }
}

#[test]
fn the_gpu_renders_a_png_and_refuses_what_it_lacks_by_name() {
    if !has_adapter() {
        return;
    }
    let dir = TempDir::new("device");
    let scene = dir.file("s.test", SCENE);
    let png = dir.path("s.png");
    let out = bin()
        .arg("render")
        .arg(&scene)
        .args(["--device", "gpu", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(image::open(&png)
        .unwrap()
        .to_rgb8()
        .pixels()
        .any(|p| p.0 != [0, 0, 0]));

    // The course's ray tracer renders there too.
    let whitted = dir.file("w.test", SCENE.replace("pathtracer", "raytracer"));
    let out = bin()
        .arg("render")
        .arg(&whitted)
        .args(["--device", "gpu", "-o"])
        .arg(dir.path("w.png"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path("w.png").exists());

    // A thin pane (a dielectric of ior 1) is the CPU's alone.
    let refused = dir.file(
        "d.test",
        SCENE.to_string() + "transmission 1 1 1\nior 1\nsphere 0 0 1 0.5\n",
    );
    let out = bin()
        .arg("render")
        .arg(&refused)
        .args(["--device", "gpu", "-o"])
        .arg(dir.path("d.png"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("thin panes"), "{err}");
    // The viewer too, before it serves anything.
    let out = bin()
        .arg("view")
        .arg(&refused)
        .args(["--device", "gpu"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("thin panes"), "{err}");
    assert!(out.stdout.is_empty(), "a URL was printed");

    // auto: the CPU instead, saying why.
    let out = bin()
        .arg("render")
        .arg(&refused)
        .args(["--device", "auto", "-o"])
        .arg(dir.path("d.png"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("rendering on the CPU"), "{err}");
    assert!(dir.path("d.png").exists());

    // A time limit stops it after whole samples: here at once, after the first dispatch.
    let out = bin()
        .arg("render")
        .arg(&scene)
        .args([
            "--device",
            "gpu",
            "--spp",
            "100000",
            "--time-limit",
            "0",
            "-o",
        ])
        .arg(dir.path("t.png"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("time limit reached after "), "{err}");
    assert!(err.contains(" of 100000 spp"), "{err}");
    assert!(dir.path("t.png").exists());
    let out = bin()
        .arg("render")
        .arg(&scene)
        .args(["--device", "gpu", "--time-limit=-1", "-o"])
        .arg(dir.path("t.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--time-limit must be"));

    let out = bin()
        .arg("render")
        .arg(&scene)
        .args(["--device", "gpu", "--stats", "-o"])
        .arg(dir.path("a.png"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("--stats"), "{err}");
}

#[test]
fn the_gpu_writes_aovs_into_the_exr() {
    if !has_adapter() {
        return;
    }
    let dir = TempDir::new("device-aov");
    let scene = dir.file("s.test", SCENE);
    let exr = dir.path("a.exr");
    let out = bin()
        .arg("render")
        .arg(&scene)
        .args(["--device", "gpu", "--aov", "depth,object", "-o"])
        .arg(&exr)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = ChannelImage::read_exr(&exr).unwrap();
    let mut names: Vec<&str> = img.channels.iter().map(|c| c.name.as_str()).collect();
    names.sort();
    assert_eq!(names, ["B", "G", "R", "depth.Z", "object.id"]);
    let ChannelSamples::F32(depth) = &img.channel("depth.Z").unwrap().samples else {
        panic!("depth is a float channel");
    };
    // The unit sphere's front is 2 from the camera at the image's centre; the corners miss.
    let centre = 4 * 8 + 4;
    assert!((depth[centre] - 2.0).abs() < 0.05, "{}", depth[centre]);
    assert_eq!(depth[0], f32::INFINITY);
    let ChannelSamples::U32(object) = &img.channel("object.id").unwrap().samples else {
        panic!("ids are a UINT channel");
    };
    assert_ne!(object[centre], u32::MAX, "the sphere has an id");
    assert_eq!(object[0], u32::MAX, "a miss has none");
}

#[test]
fn a_gpu_render_stopped_and_resumed_is_the_render_never_stopped() {
    if !has_adapter() {
        return;
    }
    let dir = TempDir::new("device-ckpt");
    let scene = dir.file("s.test", SCENE);
    let render = |extra: &[&str], out: &str| {
        bin()
            .arg("render")
            .arg(&scene)
            .args(["--size", "64x64", "--spp", "40", "-o"])
            .arg(dir.path(out))
            .args(extra)
            .output()
            .unwrap()
    };
    let stderr = |o: &std::process::Output| String::from_utf8_lossy(&o.stderr).to_string();
    let straight = render(&["--device", "gpu"], "straight.exr");
    assert!(straight.status.success(), "{}", stderr(&straight));
    let ckpt = dir.path("c.ckpt");
    let ckpt_arg = ckpt.to_str().unwrap();
    // Stopped at once: after its first dispatch (16 spp at 2^16 path samples; two on a
    // CPU adapter, which takes one a dispatch).
    let stopped = render(
        &[
            "--device",
            "gpu",
            "--time-limit",
            "0",
            "--checkpoint",
            ckpt_arg,
        ],
        "part.exr",
    );
    let e = stderr(&stopped);
    assert!(stopped.status.success(), "{e}");
    assert!(
        e.contains("time limit reached after ") && e.contains(" of 40 spp; checkpoint in "),
        "{e}"
    );
    assert!(ckpt.exists() && dir.path("part.exr").exists());

    // The CPU and a render of another spp refuse it, saying why.
    let cpu = render(&["--resume", ckpt_arg], "cpu.exr");
    assert_eq!(cpu.status.code(), Some(1));
    assert!(
        stderr(&cpu).contains("a GPU render's checkpoint: resume it with --device gpu"),
        "{}",
        stderr(&cpu)
    );
    let other = bin()
        .arg("render")
        .arg(&scene)
        .args([
            "--size", "64x64", "--spp", "41", "--device", "gpu", "--resume", ckpt_arg, "-o",
        ])
        .arg(dir.path("other.exr"))
        .output()
        .unwrap();
    assert_eq!(other.status.code(), Some(1), "{}", stderr(&other));
    assert!(
        stderr(&other).contains("spp 40 (this render: 41)"),
        "{}",
        stderr(&other)
    );

    // `auto` goes on where the checkpoint was written, to the image never stopped, and
    // removes the checkpoint once the image is written.
    let resumed = render(
        &[
            "--device",
            "auto",
            "--resume",
            ckpt_arg,
            "--checkpoint",
            ckpt_arg,
        ],
        "resumed.exr",
    );
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert!(!ckpt.exists(), "the checkpoint outlived the render");
    let bytes = |name: &str| std::fs::read(dir.path(name)).unwrap();
    assert!(
        bytes("resumed.exr") == bytes("straight.exr"),
        "the resumed image differs"
    );

    // A CPU render's checkpoint is the CPU's to resume.
    let cpu_ckpt = dir.path("cpu.ckpt");
    let cpu_run = render(
        &[
            "--time-limit",
            "0",
            "--checkpoint",
            cpu_ckpt.to_str().unwrap(),
        ],
        "cpu-part.exr",
    );
    assert!(cpu_run.status.success(), "{}", stderr(&cpu_run));
    let gpu = render(
        &["--device", "gpu", "--resume", cpu_ckpt.to_str().unwrap()],
        "g.exr",
    );
    assert_eq!(gpu.status.code(), Some(1));
    assert!(
        stderr(&gpu).contains("resume it with --device cpu"),
        "{}",
        stderr(&gpu)
    );
}

#[test]
fn the_gpu_samples_adaptively_and_says_how_many_pixels_stopped() {
    if !has_adapter() {
        return;
    }
    let dir = TempDir::new("device-adaptive");
    let scene = dir.file("s.test", SCENE);
    let out = bin()
        .arg("render")
        .arg(&scene)
        .args([
            "--size",
            "32x32",
            "--device",
            "gpu",
            "--noise-target",
            "0.1",
        ])
        .args(["--max-spp", "96", "--aov", "samples", "-o"])
        .arg(dir.path("a.exr"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("% of pixels converged"), "{err}");
    let exr = ChannelImage::read_exr(&dir.path("a.exr")).unwrap();
    let ChannelSamples::U32(counts) = &exr.channel("samples.N").unwrap().samples else {
        panic!("samples.N is not UINT");
    };
    assert!(
        counts.iter().all(|n| [32, 64, 96].contains(n)),
        "{counts:?}"
    );
    assert!(
        counts.iter().any(|&n| n < 96),
        "no pixel stopped at a 10 % target"
    );
}
