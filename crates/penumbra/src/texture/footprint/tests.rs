use super::*;
use crate::sampling::Pcg32;
use crate::texture::{ColorSpace, MipImage};

const FOV_Y: f32 = std::f32::consts::FRAC_PI_3; // 60 degrees
const HEIGHT: u32 = 480;

/// The height on a plane at distance `d`, seen head-on, of the pinhole camera's central pixel:
/// the image plane at distance 1 is 2 tan(fov / 2) high over `HEIGHT` pixels.
fn pixel_on_plane(d: f64) -> f64 {
    2.0 * d * (0.5 * FOV_Y as f64).tan() / HEIGHT as f64
}

#[test]
fn pixel_spread_is_the_angle_the_central_pixel_subtends() {
    let spread = RayCone::pixel_spread(FOV_Y, HEIGHT) as f64;
    let pixel = pixel_on_plane(1.0);
    // The exact angle between the rays through the central pixel's edges.
    let subtended = 2.0 * (0.5 * pixel).atan();
    assert!(
        (spread - subtended).abs() < 1e-5 * subtended,
        "{spread} vs {subtended}"
    );
}

#[test]
fn a_camera_cone_widens_linearly_and_restarts_after_a_diffuse_bounce() {
    let spread = RayCone::pixel_spread(FOV_Y, HEIGHT);
    let cone = RayCone::camera(spread);
    assert_eq!(cone.width, 0.0);
    let at_hit = cone.advance(3.0);
    assert!((at_hit.width as f64 - pixel_on_plane(3.0)).abs() < 1e-5 * pixel_on_plane(3.0));
    assert_eq!(at_hit.width_at(2.0), cone.width_at(5.0));
    // A mirror-like bounce on a flat surface keeps the cone; a diffuse one restarts the
    // spread from the width it arrived with.
    assert_eq!(at_hit.reflect_curved(0.0, 0.7), at_hit);
    let bounced = RayCone {
        width: at_hit.width,
        spread: 0.3,
    }
    .after_non_specular(spread);
    assert_eq!(bounced.width, at_hit.width);
    let later = bounced.advance(2.0).width as f64;
    let want = pixel_on_plane(3.0) + pixel_on_plane(2.0);
    assert!((later - want).abs() < 1e-5 * want, "{later} vs {want}");
}

/// Two parallel rays `width` apart meet a circle of `radius` at `theta` from the normal at
/// the top; the exact angle between their mirror reflections.
fn reflected_divergence(radius: f64, width: f64, theta: f64) -> f64 {
    let d = [theta.sin(), -theta.cos()];
    let across = [theta.cos(), theta.sin()];
    let top = [0.0, radius];
    let reflect = |offset: f64| {
        let o = [
            top[0] - 10.0 * radius * d[0] + offset * across[0],
            top[1] - 10.0 * radius * d[1] + offset * across[1],
        ];
        // |o + t d|^2 = r^2, the nearer root.
        let b = o[0] * d[0] + o[1] * d[1];
        let c = o[0] * o[0] + o[1] * o[1] - radius * radius;
        let t = -b - (b * b - c).sqrt();
        let n = [(o[0] + t * d[0]) / radius, (o[1] + t * d[1]) / radius];
        let dn = d[0] * n[0] + d[1] * n[1];
        [d[0] - 2.0 * dn * n[0], d[1] - 2.0 * dn * n[1]]
    };
    let (a, b) = (reflect(0.5 * width), reflect(-0.5 * width));
    (a[0] * b[0] + a[1] * b[1]).clamp(-1.0, 1.0).acos()
}

#[test]
fn a_curved_mirror_widens_the_spread_as_exact_reflection_does() {
    let (radius, width) = (2.0f64, 2e-3f64);
    for degrees in [0.0f64, 20.0, 45.0, 60.0] {
        let theta = degrees.to_radians();
        let exact = reflected_divergence(radius, width, theta);
        let cone = RayCone {
            width: width as f32,
            spread: 0.0,
        };
        let reflected = cone.reflect_curved(1.0 / radius as f32, theta.cos() as f32);
        let got = reflected.spread as f64;
        assert!(
            (got - exact).abs() < 2e-3 * exact,
            "theta {degrees}: {got} vs exact {exact}"
        );
        // A concave mirror of the same radius widens it as much: we never narrow.
        let concave = cone.reflect_curved(-1.0 / radius as f32, -theta.cos() as f32);
        assert_eq!(concave.spread, reflected.spread);
        assert_eq!(reflected.width, cone.width);
    }
}

/// lod of a footprint against log2 of texels per pixel counted by hand: a camera looks
/// head-on at a plane `d` away on which a `w` x `h` texture spans `side_u` x `side_v` world
/// units (uv 0 to 1); the central pixel, `pixel(d)` wide on the plane, covers pixel(d) / side
/// of uv per axis, times the texture's size; MIP levels are in texels of the geometric mean of
/// the axes. `cone` is the camera's cone at its origin.
fn assert_levels_are_log2_of_texels_per_pixel(cone: RayCone, pixel: impl Fn(f64) -> f64) {
    for (w, h, side_u, side_v) in [(256u32, 256u32, 2.0f64, 2.0f64), (512, 64, 3.0, 0.5)] {
        let image =
            MipImage::from_u8(w, h, 1, vec![128; (w * h) as usize], ColorSpace::Linear).unwrap();
        let ratio = (1.0 / (side_u * side_v)) as f32;
        for d in [0.05f64, 0.4, 1.0, 3.7, 25.0, 400.0] {
            let lod = image.lod(cone.advance(d as f32).footprint(1.0, ratio)) as f64;
            let texels_u = pixel(d) / side_u * w as f64;
            let texels_v = pixel(d) / side_v * h as f64;
            let want = 0.5 * (texels_u.log2() + texels_v.log2());
            assert!(
                (lod - want).abs() < 1e-4,
                "{w}x{h} d {d}: lod {lod} vs {want}"
            );
        }
    }
}

#[test]
fn the_chosen_level_is_log2_of_texels_per_pixel() {
    let spread = RayCone::pixel_spread(FOV_Y, HEIGHT);
    assert_levels_are_log2_of_texels_per_pixel(RayCone::camera(spread), pixel_on_plane);
}

/// An orthographic pixel is `view / HEIGHT` wide at every distance, and its camera's cone
/// says so.
#[test]
fn under_an_orthographic_camera_the_level_is_that_of_the_pixel_at_every_distance() {
    let view = 3.0f32;
    let camera = crate::camera::OrthographicCamera::look_at(
        Vec3::Z * 5.0,
        Vec3::ZERO,
        Vec3::Y,
        view,
        640,
        HEIGHT,
    )
    .unwrap();
    let cone = crate::camera::Camera::Orthographic(camera).pixel_cone();
    let pixel = view as f64 / HEIGHT as f64;
    assert_levels_are_log2_of_texels_per_pixel(cone, |_| pixel);
}

#[test]
fn footprints_grow_at_grazing_angles_and_degenerate_cases_are_points() {
    let head_on = Footprint::new(0.01, 1.0, 4.0);
    // log2(0.01) + 0.5 log2(4), by hand.
    assert!((head_on.log2_uv_width - (0.01f32.log2() + 1.0)).abs() < 1e-6);
    let oblique = Footprint::new(0.01, -0.25, 4.0);
    assert!((oblique.log2_uv_width - head_on.log2_uv_width - 2.0).abs() < 1e-5);
    assert!(Footprint::new(0.0, 1.0, 4.0).is_point());
    assert!(
        Footprint::new(0.01, 1.0, 0.0).is_point(),
        "a uv-degenerate triangle"
    );
    assert!(Footprint::new(0.0, 0.0, 1.0).is_point(), "0 / 0");
    assert!(Footprint::new(f32::NAN, 1.0, 1.0).is_point());
    assert_eq!(Footprint::new(0.01, 0.0, 1.0).log2_uv_width, f32::INFINITY);
}

#[test]
fn the_sphere_ratio_matches_a_small_triangle_on_the_sphere() {
    let radius = 2.0f64;
    let on_sphere = |theta: f64, phi: f64| {
        let p = Vec3::new(
            (radius * theta.sin() * phi.cos()) as f32,
            (radius * theta.sin() * phi.sin()) as f32,
            (radius * theta.cos()) as f32,
        );
        let uv = Vec2::new(
            (phi / std::f64::consts::TAU) as f32,
            (theta / std::f64::consts::PI) as f32,
        );
        (p, uv)
    };
    let step = 1e-3;
    for (theta, phi) in [(0.3f64, 0.1f64), (1.2, 2.0), (2.9, 5.0)] {
        let corners = [
            on_sphere(theta, phi),
            on_sphere(theta + step, phi),
            on_sphere(theta, phi + step),
        ];
        let small = triangle_uv_area_ratio(corners.map(|c| c.0), corners.map(|c| c.1)) as f64;
        let closed = sphere_uv_area_ratio(radius as f32, theta.sin() as f32) as f64;
        assert!(
            (small - closed).abs() < 1e-2 * closed,
            "theta {theta}: {small} vs {closed}"
        );
    }
}

#[test]
fn a_triangle_on_a_sphere_has_curvature_one_over_its_radius() {
    let mut rng = Pcg32::new(3, 5);
    let radius = 2.5f32;
    for _ in 0..50 {
        let mut direction = || {
            let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5;
            v.normalize()
        };
        let base = direction();
        let n = [
            base,
            (base + 0.1 * direction()).normalize(),
            (base + 0.1 * direction()).normalize(),
        ];
        let p = n.map(|n| n * radius);
        let k = triangle_curvature(p, n);
        assert!((k - 1.0 / radius).abs() < 1e-4, "convex: {k}");
        let inward = n.map(|n| -n);
        assert!((triangle_curvature(p, inward) + 1.0 / radius).abs() < 1e-4);
        assert_eq!(triangle_curvature(p, [n[0]; 3]), 0.0, "flat shading");
    }
    assert_eq!(triangle_curvature([Vec3::ONE; 3], [Vec3::Z; 3]), 0.0);
}
