//! The `penumbra` binary end to end: exit codes, messages, and what lands on disk.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_penumbra"))
}

struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let p = std::env::temp_dir().join(format!("penumbra-cli-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    fn file(&self, name: &str, text: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }
    fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const GOOD: &str = "size 32 24\ncamera 0 0 4 0 0 0 0 1 0 45\noutput named.png\npoint 1 1 3 1 1 1\n\
                    diffuse 1 0 0\nsphere 0 0 0 1\n";

fn run(cmd: &mut Command, cwd: &Path) -> Output {
    cmd.current_dir(cwd).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn render_writes_the_output_name_and_reports_speed() {
    let d = TempDir::new("ok");
    let scene = d.file("s.test", GOOD);
    let o = run(bin().arg("render").arg(&scene), &d.0);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        d.0.join("named.png").is_file(),
        "the scene's output name is used"
    );
    let err = stderr(&o);
    assert!(
        err.contains("Mrays/s") && err.contains("rendered 32x24"),
        "{err}"
    );
    assert_eq!(
        d.entries(),
        ["named.png", "s.test"],
        "no temporary files left"
    );
    // -o overrides, and --threads 1 gives the same bytes.
    let o = run(
        bin().args([
            "render",
            "s.test",
            "-o",
            "other.png",
            "--threads",
            "1",
            "-q",
        ]),
        &d.0,
    );
    assert!(o.status.success());
    assert!(o.stderr.is_empty(), "-q prints nothing");
    let a = std::fs::read(d.0.join("named.png")).unwrap();
    let b = std::fs::read(d.0.join("other.png")).unwrap();
    assert_eq!(a, b);
}

#[test]
fn parse_errors_exit_1_with_one_line_and_write_nothing() {
    let d = TempDir::new("bad");
    let scene = d.file("bad.test", &format!("{GOOD}tri 0 1 2\n"));
    let o = run(bin().arg("render").arg(&scene).args(["-o", "x.png"]), &d.0);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("bad.test:7: tri: vertex index 0 out of range"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    assert_eq!(d.entries(), ["bad.test"], "no output file on error");
}

#[test]
fn missing_scene_and_bad_arguments_are_reported() {
    let d = TempDir::new("missing");
    let o = run(bin().args(["render", "nope.test"]), &d.0);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nope.test"), "{}", stderr(&o));
    let o = run(bin().args(["render"]), &d.0);
    assert_eq!(o.status.code(), Some(2), "usage errors exit 2");
    let scene = d.file("s.test", GOOD);
    let o = run(bin().arg("render").arg(&scene).args(["-o", "x.jpg"]), &d.0);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("unsupported output format"));
}

#[test]
fn unwritable_output_fails_before_rendering() {
    let d = TempDir::new("unwritable");
    let scene = d.file("s.test", GOOD);
    let o = run(
        bin()
            .arg("render")
            .arg(&scene)
            .args(["-o", "/nonexistent-dir/out.png"]),
        &d.0,
    );
    assert_eq!(o.status.code(), Some(3));
    let err = stderr(&o);
    assert!(
        err.contains("/nonexistent-dir/out.png") && !err.contains("rendered"),
        "{err}"
    );
}

#[test]
fn never_writes_over_the_input_scene() {
    let d = TempDir::new("overwrite");
    let scene = d.file("s.png", GOOD);
    let o = run(bin().arg("render").arg(&scene).arg("-o").arg(&scene), &d.0);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), GOOD);
}

#[test]
fn unknown_commands_warn_and_strict_refuses() {
    let d = TempDir::new("strict");
    let scene = d.file("s.test", &format!("{GOOD}frobnicate 1\n"));
    let o = run(bin().arg("render").arg(&scene).arg("-q"), &d.0);
    assert!(o.status.success());
    assert!(stderr(&o).contains("s.test:7: warning: unknown command `frobnicate` ignored"));
    let o = run(bin().arg("render").arg(&scene).arg("--strict"), &d.0);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn info_lists_counts_bounds_and_settings() {
    let d = TempDir::new("info");
    let scene = d.file("s.test", GOOD);
    let o = run(bin().arg("info").arg(&scene), &d.0);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "image       32 x 24",
        "output      named.png",
        "1 spheres",
        "lights      1 (1 point)",
        "bounds      [-1.0000, -1.0000, -1.0000] - [1.0000, 1.0000, 1.0000]",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
    assert!(d.entries() == ["s.test"], "info writes nothing");
}
