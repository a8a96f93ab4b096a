use super::*;
use crate::camera::Camera;
use crate::format::test_scene::{load_str, ParseOptions};
use crate::math::lanes::F32s;
use crate::math::Vec2;
use crate::sampling::Pcg32;
use crate::texture::RayCone;
use glam::DVec3;

const W: u32 = 40;
const H: u32 = 30;
const VIEW: f32 = 3.0;
/// An off-centre screen window: 4 x 3 world units, look-from a quarter of the way across
/// and a third of the way up.
const WINDOW: ScreenWindow = ScreenWindow {
    x: [-1.0, 3.0],
    y: [-1.0, 2.0],
};

/// A camera looking down and sideways, with an up vector not perpendicular to the view.
fn tilted() -> (Vec3, Vec3, Vec3, OrthographicCamera) {
    let (from, at, up) = (
        Vec3::new(1.0, 2.0, 6.0),
        Vec3::new(-0.5, 0.25, 0.0),
        Vec3::new(0.1, 1.0, 0.0),
    );
    let camera = OrthographicCamera::look_at(from, at, up, VIEW, W, H).unwrap();
    (from, at, up, camera)
}

/// The look-at frame in f64, worked out here from its definition: right, up, and the view.
fn frame(from: Vec3, at: Vec3, up: Vec3) -> [DVec3; 3] {
    let w = (from - at).as_dvec3().normalize();
    let u = up.as_dvec3().cross(w).normalize();
    [u, w.cross(u), -w]
}

#[test]
fn rays_are_parallel_and_start_on_the_plane_through_look_from() {
    let (from, at, up, camera) = tilted();
    let [_, _, view] = frame(from, at, up);
    for (x, y) in [
        (0.0, 0.0),
        (20.0, 15.0),
        (0.5, 29.5),
        (39.9, 3.25),
        (40.0, 30.0),
    ] {
        let ray = camera.ray(x, y);
        assert!(
            (ray.dir.as_dvec3() - view).length() < 1e-6,
            "({x}, {y}): {:?}",
            ray.dir
        );
        assert_eq!(ray.dir, camera.ray(0.0, 0.0).dir, "all directions equal");
        let off_plane = (ray.origin - from).as_dvec3().dot(view);
        assert!(off_plane.abs() < 1e-6, "({x}, {y}): {off_plane}");
    }
    assert_eq!(
        camera.ray(20.0, 15.0).origin,
        from,
        "the centre ray starts at look-from"
    );
}

#[test]
fn the_view_edges_lie_half_its_height_and_width_from_its_centre() {
    let (from, at, up, camera) = tilted();
    let [u, v, _] = frame(from, at, up);
    let (half_w, half_h) = (0.5 * VIEW as f64 * W as f64 / H as f64, 0.5 * VIEW as f64);
    assert_eq!(camera.view_size(), [VIEW * W as f32 / H as f32, VIEW]);
    // Raster (0, 0) is the top-left corner: left along -u, up along +v.
    for (x, y, right, upward) in [
        (0.0, 0.0, -1.0, 1.0),
        (W as f32, 0.0, 1.0, 1.0),
        (0.0, H as f32, -1.0, -1.0),
        (W as f32, H as f32, 1.0, -1.0),
        (W as f32 * 0.5, 0.0, 0.0, 1.0),
        (0.0, H as f32 * 0.5, -1.0, 0.0),
    ] {
        let want = from.as_dvec3() + u * (right * half_w) + v * (upward * half_h);
        let got = camera.ray(x, y).origin.as_dvec3();
        assert!((got - want).length() < 1e-5, "({x}, {y}): {got} vs {want}");
    }
    // Pixel centres are a pixel's world size apart, across and down.
    let step = camera.ray(1.5, 0.5).origin - camera.ray(0.5, 0.5).origin;
    assert!((step.length() - VIEW / H as f32).abs() < 1e-6);
    assert!((step.as_dvec3().normalize() - u).length() < 1e-5);
    assert_eq!(camera.pixel_size(), VIEW / H as f32);
}

#[test]
fn sixteen_rays_at_once_are_the_rays_one_at_a_time_bit_for_bit() {
    let (from, at, up, camera) = tilted();
    let shifted = OrthographicCamera::look_at_window(from, at, up, WINDOW, (W, H)).unwrap();
    let mut rng = Pcg32::new(7, 11);
    for camera in [Camera::Orthographic(camera), Camera::Orthographic(shifted)] {
        for _ in 0..20 {
            let x = F32s(std::array::from_fn(|_| {
                rng.next_f32() * (W as f32 + 2.0) - 1.0
            }));
            let y = F32s(std::array::from_fn(|_| {
                rng.next_f32() * (H as f32 + 2.0) - 1.0
            }));
            let lens = [F32s::splat(0.5); 2];
            let (origins, dirs) = camera.rays_lanes(x, y, lens);
            for k in 0..16 {
                let ray = camera.ray(x.0[k], y.0[k], Vec2::splat(0.5));
                assert_eq!(
                    (origins.lane(k), dirs.lane(k)),
                    (ray.origin, ray.dir),
                    "({}, {})",
                    x.0[k],
                    y.0[k]
                );
            }
        }
    }
}

#[test]
fn a_screen_window_places_the_image_about_look_from() {
    // pbrt-v4's orthographic raster from screen: raster x = (sx - x0) / (x1 - x0) W and
    // raster y = (y1 - sy) / (y1 - y0) H, screen units being world units on the plane
    // through look-from; so raster (x, y) starts at look-from + sx u + sy v.
    let (from, at, up, _) = tilted();
    let camera = OrthographicCamera::look_at_window(from, at, up, WINDOW, (W, H)).unwrap();
    let [u, v, view] = frame(from, at, up);
    let ([x0, x1], [y0, y1]) = (WINDOW.x, WINDOW.y);
    for (x, y) in [(0.0f32, 0.0f32), (40.0, 30.0), (10.0, 10.0), (3.5, 27.0)] {
        let sx = (x0 + x / W as f32 * (x1 - x0)) as f64;
        let sy = (y1 - y / H as f32 * (y1 - y0)) as f64;
        let want = from.as_dvec3() + u * sx + v * sy;
        let ray = camera.ray(x, y);
        assert!((ray.origin.as_dvec3() - want).length() < 1e-5, "({x}, {y})");
        assert!((ray.dir.as_dvec3() - view).length() < 1e-6);
    }
    // A window of the image's aspect centred on look-from is the camera without one.
    let centred = ScreenWindow {
        x: [-2.0, 2.0],
        y: [-1.5, 1.5],
    };
    let a = OrthographicCamera::look_at_window(from, at, up, centred, (W, H)).unwrap();
    assert_eq!(
        a,
        OrthographicCamera::look_at(from, at, up, VIEW, W, H).unwrap()
    );
    for bad in [[1.0, 1.0], [2.0, -1.0], [f32::NAN, 1.0], [-3e38, 3e38]] {
        let w = ScreenWindow {
            x: bad,
            y: [-1.0, 1.0],
        };
        let e = OrthographicCamera::look_at_window(from, at, up, w, (W, H)).unwrap_err();
        assert_eq!(e, CameraError::BadScreenWindow, "{bad:?}");
    }
}

#[test]
fn what_the_camera_reports() {
    let (from, .., camera) = tilted();
    let c = Camera::Orthographic(camera);
    assert_eq!(c.pixel_cone(), RayCone::parallel(VIEW / H as f32));
    assert_eq!(c.pixel_spread(), 0.0);
    assert!(!c.has_lens());
    assert_eq!(c.eye(), from);
    assert_eq!(c.kind_name(), "orthographic");
    assert_eq!(c.to_string(), "orthographic, view 4 x 3 (world units)");
}

#[test]
fn bad_parameters_are_refused() {
    let e = |from: Vec3, at: Vec3, up: Vec3, view: f32, w: u32| {
        OrthographicCamera::look_at(from, at, up, view, w, 10).unwrap_err()
    };
    let (z, o, y) = (Vec3::Z, Vec3::ZERO, Vec3::Y);
    for view in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        assert_eq!(e(z, o, y, view, 10), CameraError::BadHeight, "{view}");
    }
    assert_eq!(e(z, z, y, 1.0, 10), CameraError::NoViewDirection);
    assert_eq!(e(y, o, y, 1.0, 10), CameraError::UpParallelToView);
    assert_eq!(e(z, o, o, 1.0, 10), CameraError::UpParallelToView);
    assert_eq!(e(z, o, y, 1.0, 0), CameraError::EmptyImage);
    // A view too wide for f32 at this aspect ratio, or around a point too far out.
    assert_eq!(e(z, o, y, 3e38, 100), CameraError::ViewTooLarge);
    assert_eq!(
        e(Vec3::new(3e38, 0.0, 1.0), Vec3::X * 3e38, y, 1e38, 10),
        CameraError::ViewTooLarge
    );
}

/// Pixels of a 64 x 64 image whose centre ray meets an emissive sphere of radius `radius`
/// at the origin, seen by `camera` (a `.test` line).
fn covered(camera: &str, radius: f32) -> usize {
    let text = format!(
        "size 64 64\n{camera}\nintegrator raytracer\nemission 1 1 1\nsphere 0 0 0 {radius}\n"
    );
    let scene = load_str("sphere.test", &text, ParseOptions { strict: true })
        .unwrap()
        .scene;
    let (image, _) = crate::render::render(&scene, &Default::default(), &|_, _| {}, None).unwrap();
    image
        .pixels
        .iter()
        .filter(|p| p.max_element() > 0.0)
        .count()
}

/// An orthographic view of a sphere covers the pixels whose centres lie within its radius of
/// the view's centre, at any distance and from any direction; a pinhole's image shrinks.
#[test]
fn a_sphere_covers_the_same_pixels_at_any_distance() {
    // The view is 4 units over 64 pixels. A radius of sqrt(433.5) pixels keeps every pixel
    // centre (at half-integer offsets, squared distances 2k + 1/2) a whole unit of squared
    // distance from the silhouette, far beyond rounding.
    let pixel = 4.0 / 64.0;
    let radius_px2 = 433.5f64;
    let radius = (radius_px2.sqrt() * pixel) as f32;
    let centres = (-32..32).map(|a| a as f64 + 0.5);
    let inside = centres
        .clone()
        .flat_map(|a| centres.clone().map(move |b| a * a + b * b))
        .filter(|&d2| d2 < radius_px2)
        .count();
    // The closed form pi r^2 / pixel area, within the lattice's discretisation: every pixel
    // within sqrt(2)/2 of the circle can go either way.
    let area = std::f64::consts::PI * radius_px2;
    let band = std::f64::consts::PI * ((radius_px2.sqrt() + 0.75).powi(2) - radius_px2);
    assert!((inside as f64 - area).abs() < band, "{inside} vs {area}");
    let direction = Vec3::new(1.0, 2.0, 3.0).normalize();
    for distance in [2.0f32, 20.0, 200.0] {
        let from = direction * distance;
        let line = format!("orthocamera {} {} {} 0 0 0 0 1 0 4", from.x, from.y, from.z);
        assert_eq!(covered(&line, radius), inside, "distance {distance}");
    }
    let pinhole = |d: f32| covered(&format!("camera 0 0 {d} 0 0 0 0 1 0 40"), radius);
    let (near, far) = (pinhole(5.0), pinhole(20.0));
    assert!(
        near > 8 * far,
        "a pinhole's sphere shrinks: {near} vs {far}"
    );
}

/// A checkerboard of two checks per pixel, head-on: the cone is a pixel wide at any distance,
/// so the box-filtered checks average to exactly half in every pixel; without MIP mapping
/// (a point footprint) every pixel sees one check.
#[test]
fn textures_are_filtered_over_the_pixel_at_any_distance() {
    let render = |distance: f32, mipmap: &str| {
        let text = format!(
            "size 16 16\northocamera 0 0 {distance} 0 0 0 0 1 0 2\nintegrator raytracer\n\
             mipmap {mipmap}\nambient 0 0 0\ndirectional 0 0 1 1 1 1\n\
             checkerboard c 1 1 1 0 0 0 32 32\ndiffuse 1 1 1\ndiffusemap c\n\
             vertextex -1 -1 0 0 0\nvertextex 1 -1 0 1 0\nvertextex 1 1 0 1 1\n\
             vertextex -1 1 0 0 1\ntritex 0 1 2\ntritex 0 2 3\n"
        );
        let scene = load_str("checks.test", &text, ParseOptions { strict: true })
            .unwrap()
            .scene;
        crate::render::render(&scene, &Default::default(), &|_, _| {}, None)
            .unwrap()
            .0
            .pixels
    };
    for distance in [1.0, 10.0, 1000.0] {
        for p in render(distance, "on") {
            assert!((p - Vec3::splat(0.5)).abs().max_element() < 1e-3, "{p}");
        }
        for p in render(distance, "off") {
            assert!(
                p == Vec3::ZERO || (p - Vec3::ONE).abs().max_element() < 1e-6,
                "{p}"
            );
        }
    }
}
