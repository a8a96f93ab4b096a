//! The orthographic camera through the binary: `render` of an `orthocamera` scene to linear
//! EXR (a sphere's image, counted against the closed form), `info`'s camera line, and a thin
//! lens refused at its line.

mod common;
use common::{bin, read_exr, run, stderr, TempDir};

/// An emissive sphere of radius 1 seen from `distance` on +z by a 64 x 48 orthographic view
/// 3 units high (16 pixels a unit), one sample at each pixel centre.
fn sphere(distance: f32) -> String {
    format!(
        "size 64 48\northocamera 0 0 {distance} 0 0 0 0 1 0 3\nintegrator raytracer\n\
         output sphere.exr\nambient 0 0 0\nemission 2 2 2\nsphere 0 0 0 1\n"
    )
}

#[test]
fn an_orthographic_scene_renders_with_its_sphere_the_same_size_at_any_distance() {
    let d = TempDir::new("cli-ortho");
    let mut counts = Vec::new();
    for distance in [3.0, 300.0] {
        d.file("s.test", sphere(distance));
        let o = run(bin().args(["render", "s.test", "-q"]), &d.0);
        assert!(o.status.success(), "{}", stderr(&o));
        let exr = read_exr(&std::fs::read(d.path("sphere.exr")).unwrap());
        assert_eq!((exr.width, exr.height), (64, 48));
        for p in &exr.pixels {
            assert!(*p == [0.0; 3] || *p == [2.0; 3], "{p:?}");
        }
        counts.push(exr.pixels.iter().filter(|p| p[0] > 0.0).count());
    }
    assert_eq!(counts[0], counts[1]);
    // pi r^2 in pixels (r = 16), within the pixels the edge passes through.
    let area = std::f64::consts::PI * 16.0 * 16.0;
    let band = std::f64::consts::PI * (16.75f64.powi(2) - 256.0);
    assert!(
        (counts[0] as f64 - area).abs() < band,
        "{} vs {area}",
        counts[0]
    );
}

#[test]
fn info_names_the_camera() {
    let d = TempDir::new("cli-ortho-info");
    d.file("s.test", sphere(5.0));
    let o = run(bin().args(["info", "s.test", "--size", "96x32"]), &d.0);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    // A new size keeps the view's height; its width follows the aspect ratio.
    let want = "camera      orthographic, view 9 x 3 (world units)";
    assert!(out.contains(want), "missing {want:?} in\n{out}");
    d.file(
        "p.test",
        "size 8 8\ncamera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0 1\n",
    );
    let o = run(bin().args(["info", "p.test"]), &d.0);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("camera      pinhole, fovy 45.00 degrees"),
        "{out}"
    );
}

#[test]
fn a_thin_lens_with_an_orthographic_camera_is_refused_at_its_line() {
    let d = TempDir::new("cli-ortho-lens");
    d.file("s.test", format!("{}lens 0.2 4\n", sphere(5.0)));
    let o = run(bin().args(["render", "s.test", "-o", "x.png"]), &d.0);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains(
            "s.test:8: lens: a thin lens (line 8) cannot be used with an orthographic camera \
             (line 2)"
        ),
        "{err}"
    );
    assert_eq!(d.entries(), ["s.test"], "nothing written");
}
