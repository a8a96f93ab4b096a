//! pbrt-v4 files through the binary: `render` and `info` with the overrides, and bad files
//! refused with exit code 1, naming the file and line.

mod common;
use common::{bin, read_exr, run, stderr, TempDir};

/// A floor lit by an area light above it, under a glass sphere, seen from above and in front.
const SCENE: &str = r#"LookAt 0 3 -6  0 0 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" 64 "integer yresolution" 48 "string filename" "floor.png"
Sampler "zsobol" "integer pixelsamples" 16
Integrator "volpath" "integer maxdepth" 5
WorldBegin
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [8 8 8]
  Translate 0 4 0
  ReverseOrientation
  Shape "trianglemesh" "point3 P" [-1 0 -1  -1 0 1  1 0 1  1 0 -1] "integer indices" [0 1 2 0 2 3]
AttributeEnd
Texture "checks" "spectrum" "checkerboard" "float uscale" 8 "float vscale" 8
    "rgb tex1" [0.8 0.8 0.8] "rgb tex2" [0.2 0.2 0.2]
Material "diffuse" "texture reflectance" "checks"
Shape "bilinearmesh" "point3 P" [-5 0 -5  5 0 -5  -5 0 5  5 0 5] "point2 uv" [0 0 1 0 0 1 1 1]
Material "dielectric" "float eta" 1.5
AttributeBegin
  Translate 0 1 0
  Shape "sphere" "float radius" 1
AttributeEnd
"#;

#[test]
fn a_pbrt_scene_renders_with_the_overrides_and_info_describes_it() {
    let d = TempDir::new("cli-pbrt");
    d.file("floor.pbrt", SCENE);
    let o = run(
        bin()
            .args(["render", "floor.pbrt", "--size", "24x16", "--spp", "4"])
            .args(["--maxdepth", "3", "-o", "floor.exr", "-q"]),
        &d.0,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let exr = read_exr(&std::fs::read(d.0.join("floor.exr")).unwrap());
    assert_eq!((exr.width, exr.height), (24, 16));
    // The lit floor is seen: the bottom rows are not black.
    let bottom: f32 = exr.pixels[exr.width * 14..]
        .iter()
        .map(|p| p[0] + p[1] + p[2])
        .sum();
    assert!(bottom > 0.1, "{bottom}");
    let o = run(bin().args(["info", "floor.pbrt", "--maxdepth", "3"]), &d.0);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success()
            && out.contains("64 x 48")
            && out.contains("floor.png")
            && out.contains("maxdepth    3"),
        "{out}{}",
        stderr(&o)
    );
}

#[test]
fn bad_pbrt_files_exit_1_naming_the_file_and_line() {
    let d = TempDir::new("cli-pbrt-bad");
    for (text, says) in [
        (
            "WorldBegin\n\nShape \"sphere\" \"float radius\" \"one\n",
            "bad.pbrt:3:",
        ),
        ("WorldBegin\nAttributeEnd\n", "bad.pbrt:2:"),
        (
            "WorldBegin\nShape \"sphere\" \"weird radius\" 1\n",
            "unknown parameter type",
        ),
        ("Include \"bad.pbrt\"\n", "include loop"),
    ] {
        d.file("bad.pbrt", text);
        let o = run(bin().args(["render", "bad.pbrt", "-o", "x.png"]), &d.0);
        assert_eq!(o.status.code(), Some(1), "{text:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{text:?}: {}", stderr(&o));
        assert!(!d.0.join("x.png").exists());
    }
}
