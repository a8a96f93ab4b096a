use super::*;
use penumbra::format::test_scene::{load_str, ParseOptions};

const BODY: &str = "size 40 30\nspp 1\npoint 1 1 3 1 1 1\ndiffuse 1 0 0\nsphere 0 0 0 1\n";

fn scene(head: &str) -> Scene {
    load_str("s", &format!("{head}{BODY}"), ParseOptions::default())
        .unwrap()
        .scene
}

#[test]
fn exact_numbers_read_back_through_f64() {
    let hard = [
        0.1f32,
        1.0 / 3.0,
        16_777_217.0,
        f32::MIN_POSITIVE,
        1e-40,
        -2.5e7,
        45.0,
    ];
    for x in hard
        .into_iter()
        .chain((0..2000).map(|i| (i as f32 * 0.7311).sin() * 10f32.powi(i % 9 - 4)))
    {
        let text = exact(x);
        assert_eq!(text.parse::<f64>().unwrap() as f32, x, "{x} as {text}");
    }
    assert_eq!(exact(45.0), "45");
    assert_eq!(exact(0.1), "0.1");
}

#[test]
fn the_printed_lines_rebuild_the_same_camera() {
    let view = ViewCamera {
        from: [0.3, 1.7, 4.123_456_7],
        at: [0.01, -0.2, 0.0],
        up: [0.0, 1.0, 0.1],
        projection: Projection::Perspective {
            fovy: 37.77,
            aperture: 0.05,
            focus: 3.3,
        },
    };
    let rebuilt = scene(&view.test_lines());
    assert_eq!(rebuilt.camera, view.camera(40, 30).unwrap());
    let pinhole = ViewCamera {
        projection: Projection::Perspective {
            fovy: 20.0,
            aperture: 0.0,
            focus: 2.0,
        },
        ..view
    };
    // A lens earlier in the file is overridden by the printed `lens` of radius 0.
    let text = format!("lens 0.5 2\n{}", pinhole.test_lines());
    assert_eq!(scene(&text).camera, pinhole.camera(40, 30).unwrap());
    let ortho = ViewCamera {
        projection: Projection::Orthographic { height: 2.5 },
        ..view
    };
    assert_eq!(
        scene(&ortho.test_lines()).camera,
        ortho.camera(40, 30).unwrap()
    );
}

#[test]
fn a_scene_camera_is_read_back_looking_at_what_it_sees() {
    let s = scene("camera 0 0 5 0 0 0 0 1 0 45\nlens 0.1 4.5\n");
    let v = ViewCamera::of_scene(&s);
    assert_eq!(v.from, [0.0, 0.0, 5.0]);
    // The central ray meets the unit sphere at z = 1.
    assert!(
        (v.at[2] - 1.0).abs() < 1e-5 && v.at[0].abs() < 1e-6,
        "{:?}",
        v.at
    );
    match v.projection {
        Projection::Perspective {
            fovy,
            aperture,
            focus,
        } => {
            assert!((fovy - 45.0).abs() < 1e-4, "{fovy}");
            assert_eq!((aperture, focus), (0.1, 4.5));
        }
        other => panic!("{other:?}"),
    }
    let o = scene("orthocamera 0 0 5 0 0 0 0 1 0 3\n");
    assert_eq!(
        ViewCamera::of_scene(&o).projection,
        Projection::Orthographic { height: 3.0 }
    );
}

#[test]
fn unusable_parameters_are_refused() {
    let mut v = ViewCamera::of_scene(&scene("camera 0 0 5 0 0 0 0 1 0 45\n"));
    v.at = v.from;
    assert!(v.camera(40, 30).is_err());
    v.at = [f32::NAN, 0.0, 0.0];
    assert!(v.camera(40, 30).is_err());
    v.at = [0.0, 0.0, 0.0];
    v.up = [0.0, 0.0, 1.0];
    assert!(v.camera(40, 30).is_err(), "up along the view");
    v.up = [0.0, 1.0, 0.0];
    v.projection = Projection::Perspective {
        fovy: 180.0,
        aperture: 0.0,
        focus: 1.0,
    };
    assert!(v.camera(40, 30).is_err());
}
