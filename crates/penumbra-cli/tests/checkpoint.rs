//! Long renders lose nothing: checkpoints, resume, SIGKILL, SIGINT and the time limit, with
//! the real binary.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

mod common;
use common::{bin, stderr, TempDir};

/// A scene slow enough to interrupt (64 passes of about 20 ms each in the test profile) that
/// still renders in a second or two.
const SPP: u32 = 1024;

fn slow_scene(dir: &TempDir) -> PathBuf {
    let mut s = format!(
        "size 64 48\nspp {SPP}\ncamera 0 0 8 0 0 0 0 1 0 45\npoint 3 3 6 1 1 1\n\
         directional 0 1 1 0.3 0.3 0.3\nmaxdepth 4\nspecular 0.4 0.4 0.4\n"
    );
    let mut x = 12345u32;
    let mut r = || {
        x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (x >> 8) as f32 / (1u32 << 24) as f32
    };
    for _ in 0..60 {
        s += &format!("diffuse {:.3} {:.3} {:.3}\n", r(), r(), r());
        s += &format!(
            "sphere {:.3} {:.3} {:.3} {:.3}\n",
            r() * 6.0 - 3.0,
            r() * 4.0 - 2.0,
            r() * -3.0,
            0.2 + r() * 0.5
        );
    }
    let p = dir.path("slow.test");
    std::fs::write(&p, s).unwrap();
    p
}

/// The PNG of an uninterrupted render, made once for all tests.
fn reference() -> &'static [u8] {
    static PNG: OnceLock<Vec<u8>> = OnceLock::new();
    PNG.get_or_init(|| {
        let d = TempDir::new("ckpt-reference");
        let scene = slow_scene(&d);
        let out = d.path("full.png");
        let o = bin()
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(&out)
            .arg("-q")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(&out).unwrap()
    })
}

/// Samples per pixel recorded in a checkpoint's header.
fn checkpoint_samples(path: &Path) -> u32 {
    let b = std::fs::read(path).unwrap();
    u32::from_le_bytes(b[40..44].try_into().unwrap())
}

/// Waits until `path` exists while `child` runs; fails if the render ended first.
fn wait_for_file(child: &mut Child, path: &Path) {
    let start = Instant::now();
    while !path.exists() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!(
                "the render ended ({status}) before writing {}",
                path.display()
            );
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint after 2 minutes"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn start_with_checkpoints(scene: &Path, out: &Path, ckpt: &Path) -> Child {
    bin()
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(out)
        .arg("--checkpoint")
        .arg(ckpt)
        .args(["--checkpoint-every", "0"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn resume(scene: &Path, out: &Path, ckpt: &Path) -> Output {
    bin()
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(out)
        .arg("--resume")
        .arg(ckpt)
        .arg("--checkpoint")
        .arg(ckpt)
        .arg("-q")
        .output()
        .unwrap()
}

#[test]
fn killed_with_sigkill_and_resumed_gives_the_same_png() {
    let want = reference();
    let d = TempDir::new("ckpt-sigkill");
    let scene = slow_scene(&d);
    let (out, ckpt) = (d.path("out.png"), d.path("c.ckpt"));
    let mut child = start_with_checkpoints(&scene, &out, &ckpt);
    wait_for_file(&mut child, &ckpt);
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    assert!(!status.success(), "killed, not finished: {status}");
    assert!(!out.exists(), "no image from a killed render");
    let done = checkpoint_samples(&ckpt);
    assert!(
        done > 0 && done < SPP && done.is_multiple_of(16),
        "killed mid-render after whole passes: {done}"
    );

    let o = resume(&scene, &out, &ckpt);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(&out).unwrap() == want,
        "resumed image differs from the uninterrupted one"
    );
    assert!(
        !ckpt.exists(),
        "the checkpoint is removed once the image is written"
    );
}

#[test]
fn sigint_saves_a_checkpoint_and_the_image_then_exits_130() {
    let want = reference();
    let d = TempDir::new("ckpt-sigint");
    let scene = slow_scene(&d);
    let (out, ckpt) = (d.path("out.png"), d.path("c.ckpt"));
    let mut child = start_with_checkpoints(&scene, &out, &ckpt);
    wait_for_file(&mut child, &ckpt);
    let k = Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(k.success());
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted after") && err.contains("--resume"),
        "{err}"
    );
    let done = checkpoint_samples(&ckpt);
    assert!(done > 0 && done < SPP, "{done}");
    assert!(out.is_file(), "the image so far is written");
    assert!(
        std::fs::read(&out).unwrap() != want,
        "a partial image, not the final one"
    );

    let o = resume(&scene, &out, &ckpt);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(&out).unwrap() == want,
        "resumed image differs from the uninterrupted one"
    );
}

#[test]
fn a_checkpoint_of_another_render_is_refused() {
    let d = TempDir::new("ckpt-mismatch");
    let scene = d.path("s.test");
    let text =
        "size 16 12\nspp 48\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 1 1 3 1 1 1\nsphere 0 0 0 1\n";
    std::fs::write(&scene, text).unwrap();
    let (out, ckpt) = (d.path("o.png"), d.path("c.ckpt"));
    let o = bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .args(["--time-limit", "0", "--checkpoint"])
        .arg(&ckpt)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("time limit reached after 16 of 48 spp"),
        "{}",
        stderr(&o)
    );
    assert_eq!(checkpoint_samples(&ckpt), 16);

    let refused = |extra: &[&str], scene: &Path| {
        let o = bin()
            .arg("render")
            .arg(scene)
            .arg("-o")
            .arg(&out)
            .arg("--resume")
            .arg(&ckpt)
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        stderr(&o)
    };
    let e = refused(&["--seed", "5"], &scene);
    assert!(
        e.contains("c.ckpt") && e.contains("seed 0 (this render: 5)"),
        "{e}"
    );
    let e = refused(&["--spp", "64"], &scene);
    assert!(e.contains("spp 48 (this render: 64)"), "{e}");
    let other = d.path("t.test");
    std::fs::write(&other, text.replace("sphere 0 0 0 1", "sphere 0 0 0 0.9")).unwrap();
    let e = refused(&[], &other);
    assert!(e.contains("scene hash"), "{e}");
    let bigger = d.path("u.test");
    std::fs::write(&bigger, text.replace("size 16 12", "size 20 12")).unwrap();
    let e = refused(&[], &bigger);
    assert!(e.contains("image size 16x12 (this render: 20x12)"), "{e}");

    std::fs::write(&ckpt, b"not a checkpoint").unwrap();
    let e = refused(&[], &scene);
    assert!(e.contains("not a penumbra checkpoint"), "{e}");
}

#[test]
fn time_limit_writes_what_it_has() {
    let d = TempDir::new("ckpt-timelimit");
    let scene = slow_scene(&d);
    let out = d.path("t.png");
    let start = Instant::now();
    let o = bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .args(["--time-limit", "0.2"])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("time limit reached after") && err.contains(&format!("of {SPP} spp")),
        "{err}"
    );
    assert!(out.is_file());
    // The pass in flight at the deadline is abandoned: well under the full render's time.
    assert!(
        start.elapsed() < Duration::from_secs(30),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn an_unwritable_checkpoint_fails_before_rendering() {
    let d = TempDir::new("ckpt-unwritable");
    let scene = slow_scene(&d);
    let start = Instant::now();
    let o = bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(d.path("o.png"))
        .args(["--checkpoint", "/nonexistent-dir/c.ckpt"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("/nonexistent-dir/c.ckpt"),
        "{}",
        stderr(&o)
    );
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "refused before the render"
    );
    assert!(!d.path("o.png").exists());
}
