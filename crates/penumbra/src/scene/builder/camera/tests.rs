use crate::camera::{Camera, CameraError, ThinLens};
use crate::math::Vec3;
use crate::scene::{BuildError, SceneBuilder};
use crate::texture::RayCone;

/// A builder of an 8 x 6 image with `camera` applied to it.
fn built(camera: impl FnOnce(&mut SceneBuilder)) -> Result<crate::scene::Scene, BuildError> {
    let mut b = SceneBuilder::new();
    b.size(8, 6);
    camera(&mut b);
    b.build()
}

#[test]
fn orthographic_parameters_are_refused_with_the_reason() {
    let (z, o, y) = (Vec3::Z, Vec3::ZERO, Vec3::Y);
    let nan = Vec3::splat(f32::NAN);
    let camera = |e| BuildError::Camera(e);
    let cases = [
        ((z, z, y, 1.0), camera(CameraError::NoViewDirection)),
        ((y, o, y, 1.0), camera(CameraError::UpParallelToView)),
        ((z, o, o, 1.0), camera(CameraError::UpParallelToView)),
        ((z, o, y, 0.0), camera(CameraError::BadHeight)),
        ((z, o, y, -2.0), camera(CameraError::BadHeight)),
        ((z, o, y, f32::NAN), camera(CameraError::BadHeight)),
        ((z, o, y, f32::INFINITY), camera(CameraError::BadHeight)),
        ((nan, o, y, 1.0), BuildError::NotFinite("camera position")),
        (
            (z, Vec3::INFINITY, y, 1.0),
            BuildError::NotFinite("camera target"),
        ),
        ((z, o, nan, 1.0), BuildError::NotFinite("camera up vector")),
        (
            (Vec3::X * 3e38, Vec3::X * -3e38, y, 1.0),
            BuildError::NotFinite("camera view direction"),
        ),
        (
            (Vec3::new(2e38, 0.0, 1.0), Vec3::X * 2e38, y, 2e38),
            camera(CameraError::ViewTooLarge),
        ),
    ];
    for ((from, at, up, height), want) in cases {
        let what = format!("{from} {at} {up} {height}");
        let checked = SceneBuilder::check_orthographic_camera(from, at, up, height);
        assert_eq!(
            checked.map_err(|e| e.to_string()),
            Err(want.to_string()),
            "{what}"
        );
        // Scenes made without a reader (the Python builder) are refused when built.
        let build = built(|b| b.orthographic_camera(from, at, up, height));
        assert_eq!(build.err(), Some(want), "{what}");
    }
    assert_eq!(
        camera(CameraError::BadHeight).to_string(),
        "bad camera: the view height must be a positive finite number"
    );
    assert_eq!(
        SceneBuilder::check_orthographic_camera(z, o, y, 1e-3),
        Ok(())
    );
}

#[test]
fn a_thin_lens_is_refused_with_an_orthographic_camera() {
    let ortho = |radius: f32| {
        built(|b| {
            b.orthographic_camera(Vec3::Z, Vec3::ZERO, Vec3::Y, 2.0);
            b.settings.lens = Some(ThinLens {
                aperture_radius: radius,
                focus_distance: 3.0,
            });
        })
    };
    let e = ortho(0.1).unwrap_err();
    assert_eq!(e, BuildError::LensWithOrthographic);
    assert!(
        e.to_string()
            .contains("a thin lens cannot be used with an orthographic camera"),
        "{e}"
    );
    // Radius 0 is no lens.
    assert!(matches!(
        ortho(0.0).unwrap().camera,
        Camera::Orthographic(_)
    ));
}

#[test]
fn the_last_camera_set_is_the_scenes() {
    let (from, at, up) = (Vec3::new(0.0, 1.0, 5.0), Vec3::ZERO, Vec3::Y);
    let ortho_last = built(|b| {
        b.camera(from, at, up, 45.0);
        b.orthographic_camera(from, at, up, 2.0);
    });
    let Camera::Orthographic(c) = ortho_last.unwrap().camera else {
        panic!("the orthographic camera, set last");
    };
    assert_eq!(c.view_size(), [8.0 / 3.0, 2.0]);
    let pinhole_last = built(|b| {
        b.orthographic_camera(from, at, up, 2.0);
        b.camera(from, at, up, 45.0);
    });
    assert!(matches!(pinhole_last.unwrap().camera, Camera::Pinhole(_)));
}

#[test]
fn camera_cones_start_as_the_camera_says_unless_mip_mapping_is_off() {
    let scene = |ortho: bool, mipmap: bool| {
        built(|b| {
            let (from, at, up) = (Vec3::Z * 4.0, Vec3::ZERO, Vec3::Y);
            match ortho {
                true => b.orthographic_camera(from, at, up, 3.0),
                false => b.camera(from, at, up, 40.0),
            }
            b.settings.mipmap = mipmap;
        })
        .unwrap()
    };
    let ortho = scene(true, true);
    assert_eq!(
        ortho.camera_cone(),
        RayCone::parallel(0.5),
        "3 units over 6 pixels"
    );
    assert_eq!(ortho.camera_cone(), ortho.camera.pixel_cone());
    let pinhole = scene(false, true);
    assert_eq!(
        pinhole.camera_cone(),
        RayCone::camera(pinhole.camera.pixel_spread())
    );
    assert!(pinhole.camera_cone().spread > 0.0);
    for ortho in [true, false] {
        assert_eq!(scene(ortho, false).camera_cone(), RayCone::camera(0.0));
    }
}
