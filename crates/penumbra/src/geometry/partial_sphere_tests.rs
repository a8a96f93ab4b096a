//! Partial spheres against closed forms: hits solved in f64 and clipped independently, the
//! inside seen through the opening, uv and frames at known points, bounds, area sampling,
//! and pbrt's clamps.

use super::*;
use crate::sampling::Pcg32;
use std::f32::consts::PI;
use std::f64::consts::TAU as TAU64;

/// The hemisphere below its centre (a bowl, open upward) of radius 2 about `c`.
fn bowl(c: Vec3) -> PartialSphere {
    PartialSphere::new(c, 2.0, -5.0, 0.0, 360.0)
}

/// The nearest hit in `(t_min, t_max)` on the clipped sphere, from both roots of the whole
/// sphere solved in f64 and each clipped in f64: the truth the f32 test is held to, with
/// the distance (in radians or heights) of that root from the nearest clip edge.
fn reference(s: &PartialSphere, ray: &Ray) -> Option<(f64, f64)> {
    let (o, d) = ((ray.origin - s.center).as_dvec3(), ray.dir.as_dvec3());
    let r = s.radius as f64;
    let (a, b, c) = (d.dot(d), o.dot(d), o.dot(o) - r * r);
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let mut roots = [(-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a];
    roots.sort_by(f64::total_cmp);
    roots.into_iter().find_map(|t| {
        if !(t > ray.t_min as f64 && t < ray.t_max as f64) {
            return None;
        }
        let p = o + d * t;
        let phi = (-p.z).atan2(p.x).rem_euclid(TAU64);
        let (lo, hi, pm) = (s.y_min as f64, s.y_max as f64, s.phi_max as f64);
        let inside = p.y >= lo && p.y <= hi && phi <= pm;
        // How far from a clip edge: heights in units of r, the azimuth in radians times rho.
        let rho = (p.x * p.x + p.z * p.z).sqrt() / r;
        let edge = [
            (p.y - lo).abs() / r,
            (p.y - hi).abs() / r,
            phi * rho,
            (pm - phi).abs() * rho,
        ]
        .into_iter()
        .fold(f64::INFINITY, f64::min);
        inside.then_some((t, edge))
    })
}

fn random_clip(rng: &mut Pcg32) -> PartialSphere {
    let r = 0.3 + 2.0 * rng.next_f32();
    let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 4.0 - 2.0;
    let a = (rng.next_f32() * 2.0 - 1.0) * r;
    let b = (rng.next_f32() * 2.0 - 1.0) * r;
    let phi = 20.0 + 340.0 * rng.next_f32();
    PartialSphere::new(c, r, a, b, phi)
}

#[test]
fn hits_match_the_f64_roots_clipped_independently() {
    let mut rng = Pcg32::new(0x5ee, 3);
    let (mut hits, mut inner, mut checked) = (0, 0, 0);
    for _ in 0..200 {
        let s = random_clip(&mut rng);
        for _ in 0..200 {
            // Origins around and inside the sphere, aimed at points near it.
            let o = s.center
                + (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0)
                    * (4.0 * s.radius);
            let target = s.center
                + (Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0)
                    * s.radius;
            let ray = Ray::new(o, target - o);
            let want = reference(&s, &ray);
            let got = s.intersect(&ray);
            match (want, got) {
                // Within rounding of a clip edge either answer is right.
                (Some((_, edge)), _) if edge < 1e-4 => continue,
                (Some((t, _)), Some(g)) => {
                    assert!(
                        (g as f64 - t).abs() < 1e-4 * t.max(1.0),
                        "{s:?} {ray:?}: {g} vs {t}"
                    );
                    hits += 1;
                    let n = s.surface(ray.at(g)).n;
                    inner += (n.dot(ray.dir) > 0.0) as usize;
                }
                (None, None) => {}
                (Some((t, _)), None) => panic!("{s:?} {ray:?}: missed the hit at {t}"),
                (None, Some(g)) => {
                    // A miss in f64 may be a hit in f32 only within rounding of an edge.
                    let q = ray.at(g) - s.center;
                    let q = q * (s.radius / q.length());
                    let (dy, phi) = (
                        (q.y - s.y_min).abs().min((q.y - s.y_max).abs()),
                        phi_of(q.x, q.z),
                    );
                    let near_edge = dy < 1e-4 * s.radius
                        || phi < 1e-4
                        || (phi - s.phi_max).abs() < 1e-4
                        || ray.dir.normalize().dot(q.normalize()).abs() < 1e-3;
                    assert!(near_edge, "{s:?} {ray:?}: a hit at {g} where f64 has none");
                }
            }
            checked += 1;
        }
    }
    // Meaningful: many hits, and many of them the inside seen through an opening.
    assert!(
        hits > 8000 && inner > 1000,
        "{hits} hits, {inner} inside, {checked} rays"
    );
}

#[test]
fn the_inside_shows_through_the_opening() {
    let c = Vec3::new(1.0, -1.0, 0.5);
    let s = bowl(c);
    // Straight down into the bowl off its axis: the near root (top, clipped) is skipped
    // for the far one, on the bottom, seen from inside.
    let ray = Ray::new(c + Vec3::new(0.6, 10.0, 0.0), -Vec3::Y);
    let t = s.intersect(&ray).expect("the bowl's inside");
    let want = 10.0 + (4.0f32 - 0.36).sqrt();
    assert!((t - want).abs() < 1e-5, "{t} vs {want}");
    let hit = s.surface(ray.at(t));
    assert!(hit.p.y < c.y && hit.n.dot(ray.dir) > 0.0, "{hit:?}");
    // From below the outside of the bottom is hit first.
    let up = Ray::new(c + Vec3::new(0.6, -10.0, 0.0), Vec3::Y);
    let t = s.intersect(&up).unwrap();
    assert!((t - (20.0 - want)).abs() < 1e-5, "{t}");
    assert!(s.surface(up.at(t)).n.dot(up.dir) < 0.0);
    // Across the opening above the rim: nothing.
    let over = Ray::new(c + Vec3::new(-5.0, 0.1, 0.0), Vec3::X);
    assert_eq!(s.intersect(&over), None);
    // A wedge cut by phi: through the cut the inner wall is hit from inside. phi_max 90:
    // kept where x >= 0 and z <= 0; from +z toward -z along x = 0.5 the near wall (z > 0)
    // is cut away.
    let w = PartialSphere::new(Vec3::ZERO, 1.0, -1.0, 1.0, 90.0);
    let ray = Ray::new(Vec3::new(0.5, 0.0, 5.0), -Vec3::Z);
    let t = w.intersect(&ray).unwrap();
    assert!((t - (5.0 + 0.75f32.sqrt())).abs() < 1e-5, "{t}");
    assert!(w.surface(ray.at(t)).n.dot(ray.dir) > 0.0);
    // And along x = -0.5 both walls are cut: a miss.
    assert_eq!(
        w.intersect(&Ray::new(Vec3::new(-0.5, 0.0, 5.0), -Vec3::Z)),
        None
    );
}

#[test]
fn uv_normals_and_derivatives_are_pbrts_at_known_points() {
    let r = 2.0;
    // Heights 0..r (the upper hemisphere) and a half turn: theta runs pi/2 (v 0) to 0 (v 1).
    let s = PartialSphere::new(Vec3::new(0.5, 0.0, -1.0), r, 0.0, r, 180.0);
    for (phi, theta) in [
        (0.3f32, 1.2f32),
        (1.5, 0.4),
        (3.0, 1.5),
        (0.0, 0.7),
        (2.2, 0.05),
    ] {
        let at = |phi: f32, theta: f32| {
            s.center
                + Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    -theta.sin() * phi.sin(),
                ) * r
        };
        let p = at(phi, theta);
        let h = s.surface(p);
        assert!((h.p - p).length() < 1e-5);
        assert!((h.n - (p - s.center) / r).length() < 1e-6);
        let (u, v) = (phi / PI, (theta - FRAC_PI_2) / (0.0 - FRAC_PI_2));
        assert!(
            (h.uv - Vec2::new(u, v)).length() < 1e-5,
            "{:?} vs {u} {v}",
            h.uv
        );
        // dp/du and dp/dv are the derivatives of p(u, v) = at(u pi, pi/2 (1 - v)).
        let e = 1e-3;
        let dpdu = (at((u + e) * PI, theta) - at((u - e) * PI, theta)) / (2.0 * e);
        let dpdv =
            (at(phi, FRAC_PI_2 * (1.0 - v - e)) - at(phi, FRAC_PI_2 * (1.0 - v + e))) / (2.0 * e);
        assert!(
            (h.dpdu - dpdu).length() < 1e-3 * dpdu.length(),
            "{} {dpdu}",
            h.dpdu
        );
        assert!(
            (h.dpdv - dpdv).length() < 1e-3 * dpdv.length(),
            "{} {dpdv}",
            h.dpdv
        );
        // pbrt's frame: dp/du x dp/dv is the outward normal.
        assert!(h.dpdu.cross(h.dpdv).normalize().dot(h.n) > 0.9999);
    }
    // Exact values: the rim at phi = pi/2 (x = 0, z = -r) is uv (1/2, 0), the pole (0, 1).
    let rim = s.surface(s.center + Vec3::new(0.0, 0.0, -r));
    assert!(
        (rim.uv - Vec2::new(0.5, 0.0)).length() < 1e-6,
        "{:?}",
        rim.uv
    );
    assert!((rim.n - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
    let pole = s.surface(s.center + Vec3::new(0.0, r, 0.0));
    assert_eq!(pole.uv, Vec2::new(0.0, 1.0));
    assert!(pole.dpdu.length() > 0.0 && pole.dpdu.is_finite() && pole.dpdv.is_finite());
}

#[test]
fn bounds_hold_every_point_and_are_tight() {
    let mut rng = Pcg32::new(0xb0, 1);
    for _ in 0..100 {
        let s = random_clip(&mut rng);
        if s.area() <= 0.0 {
            continue;
        }
        let b = s.bounds();
        let mut lo = Vec3::INFINITY;
        let mut hi = Vec3::NEG_INFINITY;
        for i in 0..=64 {
            for j in 0..=64 {
                let u = Vec2::new(i as f32 / 64.0, j as f32 / 64.0).min(Vec2::splat(0.9999999));
                let (p, _) = s.sample(u);
                assert!(
                    p.cmpge(b.min - 1e-5).all() && p.cmple(b.max + 1e-5).all(),
                    "{s:?}: {p} outside {b:?}"
                );
                (lo, hi) = (lo.min(p), hi.max(p));
            }
        }
        let d = b.diagonal();
        assert!(
            ((lo - b.min) / d).max_element() < 0.02,
            "{s:?}: {lo} vs {b:?}"
        );
        assert!(
            ((b.max - hi) / d).max_element() < 0.02,
            "{s:?}: {hi} vs {b:?}"
        );
    }
}

#[test]
fn samples_cover_the_clipped_area_uniformly() {
    // Uniform by area: the share of samples in any sub-zone of heights y0..y1 and
    // azimuths 0..phi1 is its area's share, (y1 - y0) phi1 / ((y_max - y_min) phi_max).
    let s = PartialSphere::new(Vec3::new(0.0, 1.0, 0.0), 1.5, -1.0, 1.2, 250.0);
    assert!((s.area() - 250f32.to_radians() * 1.5 * 2.2).abs() < 1e-5);
    let mut rng = Pcg32::new(9, 9);
    let n = 200_000;
    let (y0, y1, phi1) = (-0.2f32, 0.9f32, 1.9f32);
    let mut inside = 0;
    for _ in 0..n {
        let (p, nrm) = s.sample(Vec2::new(rng.next_f32(), rng.next_f32()));
        let q = p - s.center;
        assert!((q.length() - 1.5).abs() < 1e-5 && (nrm - q / 1.5).length() < 1e-5);
        let phi = phi_of(q.x, q.z);
        assert!(q.y >= s.y_min - 1e-5 && q.y <= s.y_max + 1e-5 && phi <= s.phi_max + 1e-5);
        inside += (q.y >= y0 && q.y < y1 && phi < phi1) as usize;
    }
    let want = ((y1 - y0) * phi1 / (2.2 * s.phi_max)) as f64;
    let got = inside as f64 / n as f64;
    let sigma = (want * (1.0 - want) / n as f64).sqrt();
    assert!((got - want).abs() < 4.0 * sigma, "{got} vs {want}");
}

#[test]
fn clips_are_clamped_as_pbrt_clamps_them() {
    // zmin > zmax: swapped. Beyond the radius: clamped to it. phimax beyond 360: 360.
    let s = PartialSphere::new(Vec3::ZERO, 1.0, 0.5, -3.0, 500.0);
    assert_eq!((s.y_min, s.y_max, s.phi_max), (-1.0, 0.5, TAU));
    assert!(!s.is_whole());
    assert!(PartialSphere::new(Vec3::ZERO, 1.0, -1.0, 7.0, 360.0).is_whole());
    // phimax <= 0 keeps no area (the builder refuses it); nothing panics on it, nor on a
    // radius that is not positive.
    let empty = PartialSphere::new(Vec3::ZERO, 1.0, -1.0, 1.0, -20.0);
    assert_eq!(empty.area(), 0.0);
    let ray = Ray::new(Vec3::new(0.3, 0.2, 5.0), -Vec3::Z);
    assert_eq!(empty.intersect(&ray), None);
    let odd = PartialSphere::new(Vec3::ZERO, -1.0, 0.0, 1.0, 90.0);
    let _ = (odd.intersect(&ray), odd.bounds());
    let nan = PartialSphere::new(Vec3::ZERO, 1.0, f32::NAN, 1.0, f32::NAN);
    let _ = nan.intersect(&ray);
}

#[test]
fn far_rays_stay_on_the_surface() {
    let s = bowl(Vec3::ZERO);
    let ray = Ray::new(Vec3::new(0.3, -1.0e4, 0.2), Vec3::Y);
    let t = s.intersect(&ray).unwrap();
    let p = ray.at(t);
    assert!((p.length() - 2.0).abs() < 2e-3, "{p}");
    assert!((s.surface(p).p.length() - 2.0).abs() < 1e-6);
}
