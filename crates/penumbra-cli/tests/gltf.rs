//! glTF files through the binary: `render` and `info` of the Khronos samples, `--camera` and
//! `--gltf-scene`, and bad files refused with exit code 1, naming the file and the JSON path.

use std::path::PathBuf;

mod common;
use common::{bin, read_exr, run, stderr, TempDir};

fn model(rel: &str) -> Option<PathBuf> {
    penumbra::test_support::shared_path(env!("CARGO_MANIFEST_DIR"), &format!("models/gltf/{rel}"))
}

#[test]
fn a_glb_renders_to_linear_exr_and_info_describes_it() {
    let Some(glb) = model("Box/glTF-Binary/Box.glb") else {
        return;
    };
    let d = TempDir::new("cli-gltf");
    let o = run(
        bin()
            .arg("render")
            .arg(&glb)
            .args(["--size", "32x24", "--spp", "4", "-o", "box.exr", "-q"]),
        &d.0,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let exr = read_exr(&std::fs::read(d.0.join("box.exr")).unwrap());
    assert_eq!((exr.width, exr.height), (32, 24));
    // The sky (radiance 1) in the corner, the red box in the middle.
    let px = |x: usize, y: usize| exr.pixels[y * exr.width + x];
    assert_eq!(px(0, 0), [1.0, 1.0, 1.0]);
    let c = px(16, 12);
    assert!(c[0] > 2.0 * c[1] && c[0] > 2.0 * c[2], "{c:?}");
    let o = run(bin().arg("info").arg(&glb), &d.0);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success() && out.contains("12 triangles") && out.contains("Box.png"),
        "{out}"
    );
}

#[test]
fn camera_and_scene_flags_choose_and_are_refused_where_they_do_not_apply() {
    let Some(gltf) = model("Cameras/glTF/Cameras.gltf") else {
        return;
    };
    let d = TempDir::new("cli-gltf-flags");
    let o = run(bin().arg("info").arg(&gltf).args(["--camera", "1"]), &d.0);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success() && out.contains("orthographic"),
        "{out}{}",
        stderr(&o)
    );
    for (flag, value, says) in [
        ("--camera", "7", "no such camera"),
        ("--camera", "nobody", "no camera of that name"),
        ("--gltf-scene", "3", "--gltf-scene 3"),
    ] {
        let o = run(
            bin()
                .arg("render")
                .arg(&gltf)
                .args([flag, value, "-o", "x.png"]),
            &d.0,
        );
        assert_eq!(o.status.code(), Some(1), "{flag} {value}");
        assert!(stderr(&o).contains(says), "{flag}: {}", stderr(&o));
        assert!(!d.0.join("x.png").exists());
    }
    d.file(
        "s.test",
        "size 4 4\ncamera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0 1\n",
    );
    let o = run(bin().args(["render", "s.test", "--camera", "0"]), &d.0);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("glTF"), "{}", stderr(&o));
}

#[test]
fn bad_gltf_files_exit_1_naming_the_file_and_the_json_path() {
    let d = TempDir::new("cli-gltf-bad");
    d.file(
        "broken.gltf",
        "{\"asset\": {\"version\": \"2.0\"}, \"scenes\": [{\"nodes\": [9]}]}",
    );
    d.file("cut.glb", "glTF\u{2}\0\0\0");
    d.file(
        "needs.gltf",
        "{\"asset\":{\"version\":\"2.0\"},\"extensionsRequired\":[\"KHR_draco_mesh_compression\"]}",
    );
    for (file, says) in [
        ("broken.gltf", "scenes[0].nodes[0]"),
        ("cut.glb", "GLB"),
        ("needs.gltf", "KHR_draco_mesh_compression"),
    ] {
        let o = run(bin().args(["render", file, "-o", "out.png"]), &d.0);
        assert_eq!(o.status.code(), Some(1), "{file}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(file) && e.contains(says), "{file}: {e}");
        assert!(!d.0.join("out.png").exists());
    }
}
