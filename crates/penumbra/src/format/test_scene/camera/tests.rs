use crate::camera::Camera;
use crate::format::test_scene::tests::assert_errors_name_their_lines;
use crate::format::test_scene::{load_str, ParseOptions};

const ORTHO: &str = "orthocamera 0 1 5 0 0 0 0 1 0 3";
const PINHOLE: &str = "camera 0 1 5 0 0 0 0 1 0 45";

fn camera(text: &str) -> Camera {
    load_str("c.test", text, ParseOptions { strict: true })
        .unwrap()
        .scene
        .camera
}

#[test]
fn orthocamera_sets_an_orthographic_camera_and_the_last_camera_wins() {
    let Camera::Orthographic(c) = camera(&format!("size 40 30\n{ORTHO}\n")) else {
        panic!("an orthographic camera");
    };
    assert_eq!(c.view_size(), [4.0, 3.0], "the width from the aspect ratio");
    assert_eq!(c.eye(), glam::Vec3::new(0.0, 1.0, 5.0));
    let last = |a: &str, b: &str| camera(&format!("size 4 4\n{a}\n{b}\n"));
    assert!(matches!(last(PINHOLE, ORTHO), Camera::Orthographic(_)));
    assert!(matches!(last(ORTHO, PINHOLE), Camera::Pinhole(_)));
    // A lens refused with the orthographic camera is fine with a later pinhole, and a lens
    // of radius 0 is none.
    assert!(matches!(
        last(&format!("{ORTHO}\nlens 0.1 3"), PINHOLE),
        Camera::ThinLens(_)
    ));
    assert!(matches!(
        last(&format!("lens 0.1 3\n{ORTHO}"), "lens 0 3"),
        Camera::Orthographic(_)
    ));
}

#[test]
fn bad_orthographic_cameras_are_errors_at_their_line() {
    assert_errors_name_their_lines(&[
        (
            "size 1 1\northocamera 1 2 3 1 2 3 0 1 0 2\n",
            2,
            "orthocamera: look-from and look-at are the same point",
        ),
        (
            "orthocamera 0 5 0 0 0 0 0 1 0 2\nsize 1 1\n",
            1,
            "orthocamera: up vector is zero or parallel to the view direction",
        ),
        (
            "\northocamera 0 0 5 0 0 0 0 1 0 0\n",
            2,
            "orthocamera: the view height must be a positive finite number",
        ),
        (
            "orthocamera 0 0 5 0 0 0 0 1 0 -2\n",
            1,
            "the view height must be",
        ),
        (
            "orthocamera 0 0 5 0 0 0 0 1 0\n",
            1,
            "orthocamera: expected 10 arguments (fromx fromy fromz atx aty atz upx upy upz \
             height), got 9",
        ),
        (
            "orthocamera 3e38 0 0 -3e38 0 0 0 1 0 2\n",
            1,
            "orthocamera: camera view direction is not a finite number",
        ),
        (
            "orthocamera 2e38 0 5 2e38 0 0 0 1 0 2e38\n",
            1,
            "orthocamera: the view's corners",
        ),
        (
            "size 4 4\northocamera 0 0 5 0 0 0 0 1 0 2\nlens 0.1 3\nsphere 0 0 0 1\n",
            3,
            "lens: a thin lens (line 3) cannot be used with an orthographic camera (line 2): \
             give the lens radius 0, or use `camera`",
        ),
        (
            "size 4 4\nlens 0.1 3\n\northocamera 0 0 5 0 0 0 0 1 0 2\nsphere 0 0 0 1\n",
            4,
            "orthocamera: a thin lens (line 2) cannot be used with an orthographic camera",
        ),
    ]);
}
