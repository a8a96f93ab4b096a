//! Emitters against closed forms: irradiance of squares, spheres and ellipsoids, where quads
//! emit and where their samples fall.

use super::*;

#[test]
fn irradiance_of_a_square_above_a_point_matches_the_closed_form() {
    // A unit-radiance square [-a, a]^2 at height h above p, facing down: E = 4 * the
    // corner-patch formula; for a -> infinity it tends to pi.
    let (a, h) = (1.0f32, 1.0f32);
    let e = Emitter::parallelogram(
        Vec3::new(-a, -a, h),
        Vec3::new(2.0 * a, 0.0, 0.0),
        Vec3::new(0.0, 2.0 * a, 0.0),
        Vec3::ONE,
    );
    let (v, k) = e.vertices();
    let got = polygon_irradiance(&v[..k], Vec3::ZERO, Vec3::Z);
    // A rectangle x by y with a corner straight above p at height h has the form factor
    // F = 1/(2 pi) (x/rx atan(y/rx) + y/ry atan(x/ry)), rx = sqrt(x^2 + h^2), and
    // E = pi L F; the square is four such rectangles.
    let f = |x: f32, y: f32| {
        let (rx, ry) = ((x * x + h * h).sqrt(), (y * y + h * h).sqrt());
        x / rx * (y / rx).atan() + y / ry * (x / ry).atan()
    };
    let want = 4.0 * std::f32::consts::PI * f(a, a) / (2.0 * std::f32::consts::PI);
    assert!((got - want).abs() < 1e-4, "{got} vs {want}");
    let big = Emitter::parallelogram(
        Vec3::new(-1e3, -1e3, 1.0),
        Vec3::new(2e3, 0.0, 0.0),
        Vec3::new(0.0, 2e3, 0.0),
        Vec3::ONE,
    );
    let (v, k) = big.vertices();
    assert!((polygon_irradiance(&v[..k], Vec3::ZERO, Vec3::Z) - std::f32::consts::PI).abs() < 2e-2);
}

#[test]
fn quad_light_emits_toward_ac_cross_ab_and_samples_inside() {
    // The course's ceiling light: ab along +z, ac along +x, so ac x ab = -y (down).
    let e = Emitter::parallelogram(
        Vec3::new(-0.25, 1.999, -0.25),
        Vec3::new(0.0, 0.0, 0.5),
        Vec3::new(0.5, 0.0, 0.0),
        Vec3::ONE,
    );
    assert!((e.normal - -Vec3::Y).length() < 1e-6);
    assert!((e.area - 0.25).abs() < 1e-6);
    let (p, _) = e.sample_area(Vec2::new(0.5, 0.5));
    assert!((p - Vec3::new(0.0, 1.999, 0.0)).length() < 1e-6);
    let down = Ray::new(Vec3::new(0.1, 3.0, 0.1), -Vec3::Y);
    assert!((e.intersect(&down).unwrap() - 1.001).abs() < 1e-5);
    let miss = Ray::new(Vec3::new(0.3, 3.0, 0.1), -Vec3::Y);
    assert!(e.intersect(&miss).is_none());
    assert_eq!(e.radiance_toward(e.normal, -Vec3::Y), Vec3::ONE);
    assert_eq!(e.radiance_toward(e.normal, Vec3::Y), Vec3::ZERO);
}

#[test]
fn triangle_samples_are_uniform() {
    let e = Emitter::triangle([Vec3::ZERO, Vec3::X, Vec3::Y], Vec3::ONE);
    let mut rng = crate::sampling::Pcg32::new(1, 1);
    let n = 40_000;
    let mut left = 0;
    for _ in 0..n {
        let (p, _) = e.sample_area(Vec2::new(rng.next_f32(), rng.next_f32()));
        assert!(p.x >= -1e-6 && p.y >= -1e-6 && p.x + p.y <= 1.0 + 1e-6);
        left += (p.x < 0.25) as u32;
    }
    // Area fraction with x < 1/4: 1 - (3/4)^2 = 7/16.
    assert!((left as f32 / n as f32 - 7.0 / 16.0).abs() < 0.01);
}

#[test]
fn sphere_light_irradiance_matches_the_closed_form() {
    // A sphere of radius r at distance d straight above a surface point gives irradiance
    // pi L (r/d)^2; tilted by angle a it gives pi L (r/d)^2 cos a while fully above the
    // horizon. Every sample lies on the visible cap, and pdf_from agrees with the sampler.
    let mut rng = crate::sampling::Pcg32::new(4, 2);
    for (r, d) in [(0.5f32, 3.0f32), (1.0, 1.2), (0.01, 50.0)] {
        let e = Emitter::sphere(
            Sphere {
                center: Vec3::new(0.0, 0.0, d),
                radius: r,
            },
            Vec3::ONE,
        );
        for tilt in [0.0f32, 0.3] {
            let n = Vec3::new(tilt.sin(), 0.0, tilt.cos());
            let count = 200_000;
            let mut sum = 0.0f64;
            for _ in 0..count {
                let s = e.sample_from(Vec3::ZERO, Vec2::new(rng.next_f32(), rng.next_f32()));
                let q = s.point;
                assert!(((q - Vec3::new(0.0, 0.0, d)).length() - r).abs() < 1e-3 * d);
                assert!(s.normal.dot(-q) > -1e-3, "sample on the hidden side");
                assert!((e.pdf_from(Vec3::ZERO, q, s.normal) - s.pdf).abs() < 1e-3 * s.pdf);
                sum += (n.dot(q.normalize()).max(0.0) / s.pdf) as f64;
            }
            let want = std::f64::consts::PI * (r as f64 / d as f64).powi(2) * tilt.cos() as f64;
            let got = sum / count as f64;
            assert!(
                (got - want).abs() < 5e-3 * want,
                "r {r} d {d}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn sphere_irradiance_matches_monte_carlo_across_the_horizon() {
    let s = Sphere {
        center: Vec3::new(0.0, 0.0, 2.0),
        radius: 1.0,
    };
    let e = Emitter::sphere(s, Vec3::ONE);
    let mut rng = crate::sampling::Pcg32::new(8, 1);
    for tilt in [0.0f32, 0.4, 1.2, 1.5, 1.9, 2.2] {
        let n = Vec3::new(tilt.sin(), 0.0, tilt.cos());
        let count = 400_000;
        let mut sum = 0.0f64;
        for _ in 0..count {
            let q = e.sample_from(Vec3::ZERO, Vec2::new(rng.next_f32(), rng.next_f32()));
            sum += (n.dot(q.point.normalize()).max(0.0) / q.pdf) as f64;
        }
        let mc = sum / count as f64;
        let closed = sphere_irradiance(&s, Vec3::ZERO, n) as f64;
        assert!(
            (mc - closed).abs() < 4e-3 * closed.max(0.05),
            "tilt {tilt}: {mc} vs {closed}"
        );
    }
}

#[test]
fn ellipsoid_light_irradiance_matches_integration_over_its_surface() {
    // The same irradiance two ways: area sampling through the emitter (pdf by solid
    // angle), and brute-force midpoint quadrature over the object-space sphere with the
    // area scale factor computed from the matrix directly.
    use crate::math::elementary::{rotate, scale, translate};
    use crate::math::Transform;
    let m = translate(0.5, 0.2, 3.0)
        * rotate(glam::DVec3::new(1.0, 2.0, 0.5), 35.0).unwrap()
        * scale(1.5, 0.4, 0.8);
    let t = Transform::from_matrix(m).unwrap();
    let e = Ellipsoid {
        sphere: Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        },
        to_world: t,
    };
    let em = Emitter::ellipsoid(e, Vec3::ONE);
    let n = Vec3::new(0.1, 0.0, 1.0).normalize();
    let mut rng = crate::sampling::Pcg32::new(2, 9);
    let count = 400_000;
    let mut mc = 0.0f64;
    for _ in 0..count {
        let s = em.sample_from(Vec3::ZERO, Vec2::new(rng.next_f32(), rng.next_f32()));
        if s.pdf > 0.0 {
            mc += (n.dot(s.point.normalize()).max(0.0) / s.pdf) as f64;
        }
    }
    mc /= count as f64;
    // Quadrature: E = sum over visible surface of cos_p cos_q / d^2 dA.
    let (steps, mut quad) = (600, 0.0f64);
    let lin = glam::DMat3::from_mat4(m);
    for i in 0..steps {
        for j in 0..2 * steps {
            let theta = (i as f64 + 0.5) / steps as f64 * std::f64::consts::PI;
            let phi = (j as f64 + 0.5) / (2 * steps) as f64 * std::f64::consts::TAU;
            let no = glam::DVec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let da_obj = theta.sin() * (std::f64::consts::PI / steps as f64).powi(2);
            let q = m.transform_point3(no);
            let nw_unnorm = lin.inverse().transpose() * no;
            let da = da_obj * lin.determinant().abs() * nw_unnorm.length();
            let nw = nw_unnorm.normalize();
            let d = q.length();
            let w = q / d;
            let (cos_p, cos_q) = (n.as_dvec3().dot(w), -nw.dot(w));
            if cos_p > 0.0 && cos_q > 0.0 {
                quad += cos_p * cos_q / (d * d) * da;
            }
        }
    }
    assert!((mc - quad).abs() < 5e-3 * quad, "{mc} vs {quad}");
}

/// The irradiance at `(0, h, 0)`, normal -y, from the one-sided zone of heights `y0..r` of a
/// unit-radiance sphere of radius `r` about the origin, over azimuths `0..phi_max`: by
/// Archimedes dA = r dphi dy, and with s = r^2 + h^2 - 2 h y the integrand
/// cos_p cos_s / d^2 = ((h^2 - r^2)^2 - s^2) / (4 h s^2) r, so that
/// E = phi_max / (8 h^2) [-k^2 / s - s] from s(r) to s(y0), k = h^2 - r^2, where the zone
/// below the horizon of the sphere seen from the point (y < r^2 / h) faces away.
fn zone_irradiance(r: f64, h: f64, y0: f64, phi_max: f64) -> f64 {
    let y0 = y0.max(r * r / h);
    let k = h * h - r * r;
    let f = |s: f64| -k * k / s - s;
    phi_max / (8.0 * h * h) * (f(r * r + h * h - 2.0 * h * y0) - f((h - r) * (h - r)))
}

#[test]
fn partial_sphere_light_irradiance_matches_the_closed_form_and_uniform_sampling() {
    use crate::geometry::{Geom, PartialSphere};
    use crate::math::Transform;
    use glam::{DMat4, DVec3};
    let mut rng = crate::sampling::Pcg32::new(8, 3);
    // Under a similarity (scale 1.5, moved): the area and the density follow the scale.
    let (scale, at) = (1.5f64, DVec3::new(0.3, -0.2, 1.0));
    let to_world = Transform::from_matrix(
        DMat4::from_translation(at) * DMat4::from_scale(DVec3::splat(scale)),
    )
    .unwrap();
    let r = 1.0f32;
    // The whole zone in view, one partly below the horizon, and an azimuth cut of each.
    for (y0, phi_deg) in [
        (0.5f32, 360.0f32),
        (-0.5, 360.0),
        (0.5, 250.0),
        (-0.8, 100.0),
    ] {
        let s = PartialSphere::new(Vec3::ZERO, r, y0, r, phi_deg);
        let p = Primitive {
            geom: Geom::PartialSphere(s),
            to_world,
        };
        let e = Emitter::primitive(p, Vec3::ONE);
        let want_area = (s.phi_max as f64) * (r - y0) as f64 * scale * scale;
        assert!(
            (e.area as f64 / want_area - 1.0).abs() < 1e-5,
            "{} vs {want_area}",
            e.area
        );
        let h = 3.0f64;
        let x = (at + DVec3::new(0.0, h * scale, 0.0)).as_vec3();
        let nx = -Vec3::Y;
        let want = zone_irradiance(
            r as f64 * scale,
            h * scale,
            y0 as f64 * scale,
            s.phi_max as f64,
        );
        let count = 200_000;
        // The emitter's own sampling by area, its solid-angle density from pdf_from too.
        let (mut sum, mut sum2) = (0.0f64, 0.0f64);
        for _ in 0..count {
            let q = e.sample_from(x, Vec2::new(rng.next_f32(), rng.next_f32()));
            if q.pdf > 0.0 {
                assert!((e.pdf_from(x, q.point, q.normal) / q.pdf - 1.0).abs() < 1e-4);
                let v = (nx.dot((q.point - x).normalize()).max(0.0) / q.pdf) as f64;
                (sum, sum2) = (sum + v, sum2 + v * v);
            }
        }
        // Uniform sampling of the whole sphere (f64, independent of the emitter), keeping
        // the points the clips keep.
        let (mut uni, mut uni2) = (0.0f64, 0.0f64);
        let big_r = r as f64 * scale;
        for _ in 0..count {
            let z = 1.0 - 2.0 * rng.next_f32() as f64;
            let a = std::f64::consts::TAU * rng.next_f32() as f64;
            let rho = (1.0 - z * z).max(0.0).sqrt();
            let n = DVec3::new(rho * a.cos(), z, -rho * a.sin());
            let phi = (-n.z).atan2(n.x).rem_euclid(std::f64::consts::TAU);
            if n.y * (r as f64) < y0 as f64 || phi > s.phi_max as f64 {
                continue;
            }
            let q = at + n * big_r;
            let d = x.as_dvec3() - q;
            let (cos_s, cos_p) = (n.dot(d) / d.length(), -nx.as_dvec3().dot(d) / d.length());
            if cos_s > 0.0 && cos_p > 0.0 {
                let v =
                    cos_s * cos_p / d.length_squared() * 4.0 * std::f64::consts::PI * big_r * big_r;
                (uni, uni2) = (uni + v, uni2 + v * v);
            }
        }
        let nf = count as f64;
        let se = |s: f64, s2: f64| ((s2 / nf - (s / nf).powi(2)) / nf).sqrt();
        let (got, uniform) = (sum / nf, uni / nf);
        for (name, v, err) in [
            ("area", got, se(sum, sum2)),
            ("uniform", uniform, se(uni, uni2)),
        ] {
            assert!(
                (v - want).abs() < 4.0 * err + 1e-6 * want,
                "zone {y0}, phimax {phi_deg}: {name} sampling {v} vs closed form {want} (se {err})"
            );
        }
    }
}

#[test]
fn annulus_light_irradiance_on_its_axis_matches_the_closed_form() {
    use crate::geometry::{Disk, Geom};
    use crate::math::Transform;
    // A unit-radiance annulus of radii ri..r seen from its axis at distance h: E = pi (r^2 /
    // (h^2 + r^2) - ri^2 / (h^2 + ri^2)), by the disk's formula for each radius.
    let mut rng = crate::sampling::Pcg32::new(5, 9);
    let (r, ri, h) = (1.2f32, 0.5f32, 1.5f32);
    let disk = Disk::new(Vec3::ZERO, Vec3::Y, r)
        .with_inner_radius(ri)
        .unwrap();
    let e = Emitter::primitive(
        Primitive {
            geom: Geom::Disk(disk),
            to_world: Transform::IDENTITY,
        },
        Vec3::ONE,
    );
    let disk_e = |a: f64| std::f64::consts::PI * a * a / (h as f64 * h as f64 + a * a);
    let want = disk_e(r as f64) - disk_e(ri as f64);
    let x = Vec3::new(0.0, h, 0.0);
    let (count, mut sum, mut sum2) = (200_000, 0.0f64, 0.0f64);
    for _ in 0..count {
        let q = e.sample_from(x, Vec2::new(rng.next_f32(), rng.next_f32()));
        if q.pdf > 0.0 {
            let v = ((-Vec3::Y).dot((q.point - x).normalize()).max(0.0) / q.pdf) as f64;
            (sum, sum2) = (sum + v, sum2 + v * v);
        }
    }
    let n = count as f64;
    let (mean, se) = (sum / n, ((sum2 / n - (sum / n).powi(2)) / n).sqrt());
    assert!(
        (mean - want).abs() < 4.0 * se + 1e-6,
        "{mean} vs {want} (se {se})"
    );
}
