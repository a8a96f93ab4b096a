//! Hostile inputs through the `penumbra` binary: exit codes (0 success, 1 bad input, 2 usage,
//! 3 render or output failure), messages, nothing written on failure, no panic text, and
//! limits checked before any work. See `docs/robustness.md`.

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

mod common;
use common::{bin, TempDir};

const GOOD: &str = "size 32 24\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 1 1 3 1 1 1\n\
                    diffuse 1 0 0\nsphere 0 0 0 1\n";

/// Runs `args` in `dir`; checks that nothing panicked and that the exit code is `code`.
fn run(dir: &Path, args: &[&str], code: i32) -> (String, Duration) {
    let start = Instant::now();
    let o: Output = bin().args(args).current_dir(dir).output().unwrap();
    let took = start.elapsed();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{args:?}: panic text on stderr:\n{err}"
    );
    assert_eq!(o.status.code(), Some(code), "{args:?}:\n{err}");
    if code == 1 || code == 3 {
        assert_eq!(err.matches("penumbra: error: ").count(), 1, "{err}");
    }
    (err, took)
}

#[test]
fn huge_images_are_refused_before_allocating() {
    let d = TempDir::new("hostile-huge");
    d.file(
        "huge.test",
        GOOD.replace("size 32 24", "size 100000 100000"),
    );
    let (err, took) = run(&d.0, &["render", "huge.test", "-o", "out.png"], 1);
    assert!(
        err.contains("huge.test:1: size: a 100000x100000 image needs about 447.0 GiB for its render buffers (48 bytes per pixel), more than the 4.0 GiB allowed: pass --max-memory 448G"),
        "{err}"
    );
    assert!(took < Duration::from_secs(20), "{took:?}");
    assert_eq!(d.entries(), ["huge.test"], "nothing written");
    // Checkpoints need a copy of the buffers.
    let (err, _) = run(
        &d.0,
        &[
            "render",
            "huge.test",
            "-o",
            "out.png",
            "--checkpoint",
            "c.ckpt",
        ],
        1,
    );
    assert!(err.contains("(96 bytes per pixel)"), "{err}");
    // info reads it without allocating the image, and says what rendering would take.
    let o = bin()
        .args(["info", "huge.test"])
        .current_dir(&d.0)
        .output()
        .unwrap();
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("memory      about 447.0 GiB of image buffers to render"),
        "{out}"
    );
    // The limit is a flag: lower it to refuse a small image, raise it to allow one.
    d.file("s.test", GOOD);
    let (err, _) = run(
        &d.0,
        &["render", "s.test", "-o", "a.png", "--max-memory", "1K"],
        1,
    );
    assert!(
        err.contains("s.test:1: size: a 32x24 image needs about 36.0 KiB"),
        "{err}"
    );
    run(
        &d.0,
        &[
            "render",
            "s.test",
            "-o",
            "a.png",
            "--max-memory",
            "64K",
            "-q",
        ],
        0,
    );
    assert!(d.0.join("a.png").is_file());
    let (err, _) = run(&d.0, &["render", "s.test", "--max-memory", "lots"], 2);
    assert!(err.contains("`lots` is not a size"), "{err}");
}

#[test]
fn huge_benchmarks_are_refused_before_any_work() {
    let d = TempDir::new("hostile-bench");
    for args in [
        ["bench", "--triangles", "100000000000"],
        ["bench", "--rays", "99999999999999"],
    ] {
        let (err, took) = run(&d.0, &args, 1);
        assert!(err.contains("more than the 4.0 GiB allowed"), "{err}");
        assert!(err.contains("fewer --triangles or --rays"), "{err}");
        assert!(took < Duration::from_secs(20), "{took:?}");
    }
}

#[test]
fn outputs_fail_fast_and_never_replace_inputs() {
    let d = TempDir::new("hostile-outputs");
    // A render that would take minutes: the bad output is reported at once.
    d.file(
        "slow.test",
        GOOD.replace("size 32 24", "size 400 400\nspp 100000"),
    );
    let (err, took) = run(
        &d.0,
        &["render", "slow.test", "-o", "/nonexistent-dir/out.png"],
        3,
    );
    assert!(
        err.contains("/nonexistent-dir/out.png: cannot write"),
        "{err}"
    );
    assert!(took < Duration::from_secs(20), "{took:?}");
    std::fs::create_dir(d.0.join("dir.png")).unwrap();
    let (err, _) = run(&d.0, &["render", "slow.test", "-o", "dir.png"], 1);
    assert!(err.contains("dir.png: is a directory"), "{err}");
    // A scene is never overwritten by its own render: not through a link named like an
    // image, and a scene named like one is refused as no scene format.
    let scene = d.file("scene.test", GOOD);
    std::os::unix::fs::symlink(&scene, d.0.join("link.png")).unwrap();
    let (err, _) = run(&d.0, &["render", "scene.test", "-o", "link.png"], 1);
    assert!(
        err.contains("refusing to write the image over the input scene"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), GOOD);
    let image_named = d.file("scene.png", GOOD);
    let (err, _) = run(&d.0, &["render", "scene.png", "-o", "./scene.png"], 1);
    assert!(err.contains("not a scene format penumbra reads"), "{err}");
    assert_eq!(std::fs::read_to_string(&image_named).unwrap(), GOOD);
    // trace: --out may be neither the mesh nor the rays.
    let mesh = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    d.file("m.obj", mesh);
    let ray: Vec<u8> = [0.2f32, 0.2, 1.0, 0.0, 0.0, -1.0, 0.0, f32::INFINITY]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    d.file("rays.bin", &ray);
    for (out, what) in [("m.obj", "mesh"), ("./rays.bin", "rays file")] {
        let (err, _) = run(
            &d.0,
            &["trace", "m.obj", "--rays", "rays.bin", "--out", out],
            1,
        );
        assert!(
            err.contains(&format!("refusing to write the hits over the input {what}")),
            "{err}"
        );
    }
    assert_eq!(std::fs::read_to_string(d.0.join("m.obj")).unwrap(), mesh);
    assert_eq!(std::fs::read(d.0.join("rays.bin")).unwrap(), ray);
    let (err, _) = run(
        &d.0,
        &["trace", "m.obj", "--rays", "rays.bin", "--out", "dir.png"],
        1,
    );
    assert!(err.contains("is a directory"), "{err}");
    // A torn rays file and a garbage mesh: bad input, and no output left behind.
    d.file("torn.bin", &ray[..31]);
    run(
        &d.0,
        &["trace", "m.obj", "--rays", "torn.bin", "--out", "hits.bin"],
        1,
    );
    let mut rng = 0x9e3779b97f4a7c15u64;
    let garbage: Vec<u8> = (0..4096)
        .map(|_| {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng as u8
        })
        .collect();
    d.file("g.ply", &garbage);
    let (err, _) = run(
        &d.0,
        &["trace", "g.ply", "--rays", "rays.bin", "--out", "hits.bin"],
        1,
    );
    assert!(err.contains("g.ply:1: (file): not a PLY file"), "{err}");
    d.file("g.obj", &garbage);
    let (err, _) = run(
        &d.0,
        &["trace", "g.obj", "--rays", "rays.bin", "--out", "hits.bin"],
        1,
    );
    assert!(
        err.contains("g.obj:1: (file): not an OBJ file: no vertex (`v`) statement"),
        "{err}"
    );
    let left: Vec<String> = d
        .entries()
        .into_iter()
        .filter(|e| e.contains("hits"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn missing_meshes_fail_before_rendering() {
    let d = TempDir::new("hostile-mesh");
    d.file(
        "s.test",
        format!("{GOOD}spp 100000\nmesh gone/missing.obj\n"),
    );
    let (err, took) = run(&d.0, &["render", "s.test", "-o", "out.png"], 1);
    assert!(err.contains("s.test:7: mesh: cannot read mesh "), "{err}");
    assert!(err.contains("missing.obj"), "{err}");
    assert!(took < Duration::from_secs(20), "{took:?}");
    assert_eq!(d.entries(), ["s.test"]);
}

#[test]
fn hostile_scene_files_exit_with_clear_messages() {
    let d = TempDir::new("hostile-scenes");
    // Truncated mid-command.
    d.file("cut.test", &GOOD[..GOOD.len() - 4]);
    let (err, _) = run(&d.0, &["render", "cut.test", "-o", "o.png"], 1);
    assert!(
        err.contains("cut.test:5: sphere: expected 4 arguments (x y z radius), got 2"),
        "{err}"
    );
    // Binary garbage.
    let garbage: Vec<u8> = (0..=255u8).cycle().take(10_000).collect();
    d.file("garbage.test", &garbage);
    let (err, _) = run(&d.0, &["render", "garbage.test", "-o", "o.png"], 1);
    assert!(err.contains("garbage.test:"), "{err}");
    // Non-UTF-8: read in a comment, named by line and column in a command.
    let latin1 = [
        b"# caf\xe9 au lait\n".as_slice(),
        GOOD.as_bytes(),
        b"sphere 1 0 0 1 # r\xe9sum\xe9\n",
    ]
    .concat();
    d.file("latin1.test", &latin1);
    run(
        &d.0,
        &["render", "latin1.test", "-o", "latin1.png", "-q"],
        0,
    );
    assert!(d.0.join("latin1.png").is_file());
    d.file("latin1-cmd.test", b"size 8 8\ncaf\xe9 au lait\n");
    let (err, _) = run(&d.0, &["info", "latin1-cmd.test"], 1);
    assert!(
        err.contains("latin1-cmd.test:2: (file): byte 0xe9 at column 4 is not valid UTF-8"),
        "{err}"
    );
    // A bad camera: its line, not only the file.
    d.file(
        "eye.test",
        GOOD.replace("camera 0 0 4 0 0 0", "camera 0 0 0 0 0 0"),
    );
    let (err, _) = run(&d.0, &["render", "eye.test", "-o", "o.png"], 1);
    assert!(
        err.contains("eye.test:2: camera: look-from and look-at are the same point"),
        "{err}"
    );
    // Deep nesting: refused at once, in bounded memory.
    d.file("deep.test", "pushTransform\n".repeat(1_000_000));
    let (err, took) = run(&d.0, &["render", "deep.test", "-o", "o.png"], 1);
    assert!(
        err.contains("deep.test:10001: pushTransform: more than 10000 nested pushTransform"),
        "{err}"
    );
    assert!(took < Duration::from_secs(20), "{took:?}");
    assert!(!d.0.join("o.png").exists());
    // BOM and mixed line endings render the same image as the plain file.
    d.file("plain.test", GOOD);
    let mixed: String = GOOD
        .lines()
        .enumerate()
        .map(|(i, l)| format!("{l}{}", ["\r\n", "\r", "\n"][i % 3]))
        .collect();
    d.file("mixed.test", format!("\u{feff}{mixed}"));
    let (err, _) = run(&d.0, &["render", "plain.test", "-o", "plain.png", "-q"], 0);
    assert!(err.is_empty(), "{err}");
    let (err, _) = run(&d.0, &["render", "mixed.test", "-o", "mixed.png", "-q"], 0);
    assert!(err.is_empty(), "no warnings: {err}");
    assert_eq!(
        std::fs::read(d.0.join("plain.png")).unwrap(),
        std::fs::read(d.0.join("mixed.png")).unwrap()
    );
    // An empty scene renders the background with a warning.
    d.file("empty.test", "size 8 8\ncamera 0 0 4 0 0 0 0 1 0 45\n");
    let (err, _) = run(&d.0, &["render", "empty.test", "-o", "empty.png", "-q"], 0);
    assert!(
        err.contains("empty.test:2: warning: the scene has no geometry"),
        "{err}"
    );
    assert!(d.0.join("empty.png").is_file());
    // Huge numbers, NaN, negative light, singular transform: one line each.
    for (text, want) in [
        (
            "sphere 0 0 0 1e39\n",
            "x.test:6: sphere: argument 4 `1e39` is not a finite number in f32 range",
        ),
        (
            "point 0 0 0 nan 1 1\n",
            "x.test:6: point: argument 4 `nan` is not a finite number in f32 range",
        ),
        (
            "point 0 0 0 -1 1 1\n",
            "x.test:6: point: colour components must not be negative",
        ),
        (
            "scale 1 0 1\n",
            "x.test:6: scale: scale factors must be non-zero",
        ),
        (
            "sphere 0 0 0 -2\n",
            "x.test:6: sphere: radius must be positive, got -2",
        ),
    ] {
        d.file("x.test", format!("{GOOD}{text}"));
        let (err, _) = run(&d.0, &["render", "x.test", "-o", "x.png"], 1);
        assert!(err.contains(want), "{text:?}: {err}");
    }
    // Unknown flags are usage errors.
    run(&d.0, &["render", "plain.test", "--frobnicate"], 2);
}
