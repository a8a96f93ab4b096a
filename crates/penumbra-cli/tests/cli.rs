//! The `penumbra` binary end to end: exit codes, messages, and what lands on disk.

mod common;
use common::{bin, read_exr, run, stderr, TempDir};

const GOOD: &str = "size 32 24\ncamera 0 0 4 0 0 0 0 1 0 45\noutput named.png\npoint 1 1 3 1 1 1\n\
                    diffuse 1 0 0\nsphere 0 0 0 1\n";

#[test]
fn render_writes_the_output_name_and_reports_speed() {
    let d = TempDir::new("cli-ok");
    let scene = d.file("s.test", GOOD);
    let o = run(bin().arg("render").arg(&scene), &d.0);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        d.0.join("named.png").is_file(),
        "the scene's output name is used"
    );
    let err = stderr(&o);
    assert!(
        err.contains("Mrays/s") && err.contains("Msamples/s") && err.contains("rendered 32x24"),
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
    let d = TempDir::new("cli-bad");
    let scene = d.file("bad.test", format!("{GOOD}tri 0 1 2\n"));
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
    let d = TempDir::new("cli-missing");
    let o = run(bin().args(["render", "nope.test"]), &d.0);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nope.test"), "{}", stderr(&o));
    let o = run(bin().args(["render"]), &d.0);
    assert_eq!(o.status.code(), Some(2), "usage errors exit 2");
    let scene = d.file("s.test", GOOD);
    for name in ["x.jpg", "x", "x.exr.tmp", "x.hdr"] {
        let o = run(bin().arg("render").arg(&scene).args(["-o", name]), &d.0);
        assert_eq!(o.status.code(), Some(1), "{name}");
        let err = stderr(&o);
        assert!(
            err.contains(&format!(
                "{name}: unsupported output format (use a .png or .exr"
            )) && !err.contains("rendered"),
            "{err}"
        );
    }
    assert_eq!(
        d.entries(),
        ["s.test"],
        "refused before rendering: nothing written"
    );
}

/// A plane facing the camera under a directional light, with the `raytracer` integrator: every
/// pixel is `ambient + diffuse * light * cos`, with cos = 0.8 (light from (0, 0.6, 0.8)):
/// (0.5, 0.25, 0.125) + (1.5, 1, 0.5) * (2, 3, 4) * 0.8 = (2.9, 2.65, 1.725), above 1.
const PLANE: &str = "size 8 6\ncamera 0 0 4 0 0 0 0 1 0 45\noutput plane.exr\nspp 4\n\
                     directional 0 0.6 0.8 2 3 4\nambient 0.5 0.25 0.125\ndiffuse 1.5 1 0.5\n\
                     vertex -10 -10 0\nvertex 10 -10 0\nvertex 10 10 0\nvertex -10 10 0\n\
                     tri 0 1 2\ntri 0 2 3\n";
const PLANE_RGB: [f32; 3] = [2.9, 2.65, 1.725];

fn assert_plane(exr: &common::Exr) {
    assert_eq!((exr.width, exr.height, exr.pixels.len()), (8, 6, 48));
    for (i, p) in exr.pixels.iter().enumerate() {
        for c in 0..3 {
            let want = PLANE_RGB[c];
            assert!(
                (p[c] - want).abs() <= 1e-5 * want,
                "pixel {i}: {p:?}, want {PLANE_RGB:?} (linear, unclamped)"
            );
        }
    }
}

/// The number before `unit` in the closing line.
fn rate(err: &str, unit: &str) -> f64 {
    let before = &err[..err
        .find(unit)
        .unwrap_or_else(|| panic!("no {unit} in {err}"))];
    before
        .trim_end()
        .rsplit([' ', ','])
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn exr_output_is_linear_and_unclamped() {
    let d = TempDir::new("cli-exr");
    let scene = d.file("plane.test", PLANE);
    let o = run(bin().arg("render").arg(&scene), &d.0);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("rendered 8x6") && err.contains("4 spp -> plane.exr"),
        "{err}"
    );
    assert!(
        rate(&err, "Msamples/s") > 0.0 && rate(&err, "Mrays/s") > 0.0,
        "{err}"
    );
    assert_eq!(
        d.entries(),
        ["plane.exr", "plane.test"],
        "no temporary files"
    );
    assert_plane(&read_exr(&std::fs::read(d.path("plane.exr")).unwrap()));

    // -o picks the format by the extension, in any case.
    let o = run(
        bin().args([
            "render",
            "plane.test",
            "-q",
            "-o",
            "p.png",
            "--threads",
            "1",
        ]),
        &d.0,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let png = std::fs::read(d.path("p.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let o = run(
        bin().args(["render", "plane.test", "-q", "-o", "UP.EXR"]),
        &d.0,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(d.path("UP.EXR")).unwrap(),
        std::fs::read(d.path("plane.exr")).unwrap(),
        "the same image, byte for byte"
    );
}

#[test]
fn a_time_limited_render_writes_its_partial_exr() {
    let d = TempDir::new("cli-exr-partial");
    // 64 spp, stopped after the first pass of 16: the plane is the same at any sample count.
    d.file("plane.test", PLANE.replace("spp 4", "spp 64"));
    let o = run(
        bin().args([
            "render",
            "plane.test",
            "--time-limit",
            "0",
            "-o",
            "part.exr",
        ]),
        &d.0,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("time limit reached after 16 of 64 spp")
            && err.contains("16 spp -> part.exr")
            && err.contains("Msamples/s"),
        "{err}"
    );
    assert_plane(&read_exr(&std::fs::read(d.path("part.exr")).unwrap()));
    assert_eq!(d.entries(), ["part.exr", "plane.test"]);
}

#[test]
fn unwritable_output_fails_before_rendering() {
    let d = TempDir::new("cli-unwritable");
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
    let d = TempDir::new("cli-overwrite");
    let scene = d.file("s.png", GOOD);
    let o = run(bin().arg("render").arg(&scene).arg("-o").arg(&scene), &d.0);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), GOOD);
}

#[test]
fn unknown_commands_warn_and_strict_refuses() {
    let d = TempDir::new("cli-strict");
    let scene = d.file("s.test", format!("{GOOD}frobnicate 1\n"));
    let o = run(bin().arg("render").arg(&scene).arg("-q"), &d.0);
    assert!(o.status.success());
    assert!(stderr(&o).contains("s.test:7: warning: unknown command `frobnicate` ignored"));
    let o = run(bin().arg("render").arg(&scene).arg("--strict"), &d.0);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn info_lists_counts_bounds_and_settings() {
    let d = TempDir::new("cli-info");
    let scene = d.file("s.test", GOOD);
    let o = run(bin().arg("info").arg(&scene), &d.0);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "image       32 x 24",
        "output      named.png",
        "1 spheres",
        "lights      1 (1 point)",
        "light split 0.0 % environment, 100.0 % point, spot and directional lights (1 of them), \
         0.0 % emitters",
        "bounds      [-1.0000, -1.0000, -1.0000] - [1.0000, 1.0000, 1.0000]",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
    assert!(d.entries() == ["s.test"], "info writes nothing");
    // A mesh's vertex data: the file's two triangles merged into world space, three corners
    // each (6 x 12 bytes), their indices (2 x 12) and materials (2 x 4).
    let quad = d.file(
        "q.test",
        "size 8 8\ncamera 0 0 4 0 0 0 0 1 0 45\nvertex -1 -1 0\nvertex 1 -1 0\n\
         vertex 1 1 0\nvertex -1 1 0\ntri 0 1 2\ntri 0 2 3\n",
    );
    let o = run(bin().arg("info").arg(&quad), &d.0);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("mesh data   104 bytes of vertex data"),
        "{out}"
    );
    std::fs::remove_file(&quad).unwrap();
    // The load's threads, as `render --threads` takes them.
    let o = run(bin().args(["info", "s.test", "--threads", "1"]), &d.0);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("to read and build, threads 1"), "{out}");
    let o = run(bin().args(["info", "s.test", "--threads", "0"]), &d.0);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--threads must be at least 1"));
    // The integrator's own settings, with the names of the scene commands.
    let traced = d.file(
        "p.test",
        format!(
            "{GOOD}integrator pathtracer\nnexteventestimation mis\nimportancesampling cosine\n\
             russianroulette on\nrrdepth 4\nfilter gaussian\n"
        ),
    );
    let o = run(bin().arg("info").arg(&traced), &d.0);
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "pathtracer  nexteventestimation mis, importancesampling cosine, russianroulette on from bounce 4",
        "sampling    stratified sampler, gaussian filter of radius 1.5",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
}

#[test]
fn missing_mesh_file_is_reported_at_its_scene_line() {
    let d = TempDir::new("cli-meshmissing");
    let scene = d.file("s.test", format!("{GOOD}mesh nowhere.obj\n"));
    let o = run(bin().arg("render").arg(&scene).args(["-o", "x.png"]), &d.0);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("s.test:7: mesh: cannot read mesh") && err.contains("nowhere.obj"),
        "{err}"
    );
    assert!(!d.0.join("x.png").exists());
}

#[test]
fn light_selection_flag_overrides_the_scene() {
    // A plane lit by two quad lights, path traced with next event estimation: the light
    // choice changes the noise, so the bytes tell which selection rendered.
    let scene = |selection: &str| {
        format!(
            "size 8 6\ncamera 0 2 4 0 0 0 0 1 0 45\nintegrator pathtracer\n\
             nexteventestimation on\nspp 4\n{selection}\ndiffuse 0.5 0.5 0.5\n\
             vertex -4 0 -4\nvertex 4 0 -4\nvertex 4 0 4\nvertex -4 0 4\ntri 0 2 1\ntri 0 3 2\n\
             quadLight -2 1 -1 0 0 1 1 0 0 5 5 5\nquadLight 1 0.5 0 0 0 0.5 0.5 0 0 1 4 1\n"
        )
    };
    let d = TempDir::new("cli-light-selection");
    d.file("default.test", scene(""));
    d.file("bvh.test", scene("lightselection bvh"));
    let render = |file: &str, args: &[&str], out: &str| {
        let o = run(
            bin().args(["render", file, "-q", "-o", out]).args(args),
            &d.0,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(d.0.join(out)).unwrap()
    };
    let power = render("default.test", &[], "a.exr");
    assert_eq!(
        render("default.test", &["--light-selection", "power"], "b.exr"),
        power
    );
    assert_eq!(
        render("bvh.test", &["--light-selection", "power"], "c.exr"),
        power
    );
    let bvh = render("bvh.test", &[], "d.exr");
    assert_ne!(bvh, power, "the tree chooses differently");
    assert_eq!(
        render("default.test", &["--light-selection", "bvh"], "e.exr"),
        bvh
    );
    let o = run(
        bin().args(["render", "default.test", "--light-selection", "tree"]),
        &d.0,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn size_integrator_maxdepth_and_envmap_flags_replace_the_scenes() {
    let d = TempDir::new("cli-overrides");
    let scene = d.file("s.test", GOOD);
    let o = run(
        bin().args([
            "render",
            "s.test",
            "-o",
            "small.exr",
            "--size",
            "12x6",
            "--integrator",
            "pathtracer",
            "--maxdepth",
            "-1",
            "--spp",
            "2",
        ]),
        &d.0,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("rendered 12x6"), "{}", stderr(&o));
    let exr = read_exr(&std::fs::read(d.0.join("small.exr")).unwrap());
    assert_eq!((exr.width, exr.height), (12, 6));
    let o = run(bin().args(["info", "s.test", "--size", "7x5"]), &d.0);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(out.contains("image       7 x 5"), "{out}");
    // Bad values are refused before anything is read, naming the flag; a missing sky names
    // its file; nothing is written.
    for (flag, value, says) in [
        ("--size", "0x4", "both sides must be at least 1"),
        ("--integrator", "bdpt", "not one of raytracer"),
        ("--maxdepth", "-3", "give -1 (unlimited)"),
        ("--envmap", "missing.hdr", "--envmap missing.hdr"),
    ] {
        let o = run(
            bin().args(["render", "s.test", "-o", "bad.png", flag, value]),
            &d.0,
        );
        assert!(!o.status.success(), "{flag} {value}");
        assert!(stderr(&o).contains(says), "{flag}: {}", stderr(&o));
        assert!(!d.0.join("bad.png").exists());
    }
    drop(scene);
}

#[test]
fn a_bare_mesh_renders_and_other_formats_are_refused() {
    let d = TempDir::new("cli-bare");
    d.file("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let o = run(
        bin().args(["render", "tri.obj", "--size", "16x12", "--spp", "2", "-q"]),
        &d.0,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.0.join("tri.png").is_file(), "named after the mesh");
    let o = run(bin().args(["info", "tri.obj"]), &d.0);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        out.contains("integrator  pathtracer") && out.contains("environment"),
        "{out}"
    );
    d.file("scene.usda", "#usda 1.0\n");
    for cmd in ["render", "info"] {
        let o = run(bin().args([cmd, "scene.usda"]), &d.0);
        assert_eq!(o.status.code(), Some(1), "{cmd}");
        assert!(
            stderr(&o).contains("not a scene format penumbra reads"),
            "{}",
            stderr(&o)
        );
    }
}
