//! The suite's analytic scene: partial spheres (pbrt's clipped `sphere`) under random affine
//! maps, crowded so that their boxes overlap, with rays into their openings; each structure
//! against brute force over the primitives' own test, to the bit as for triangles.

use super::{Accel, Seen};
use crate::accel::BruteForce;
use crate::geometry::{Geom, PartialSphere, Primitive};
use crate::math::{Aabb, Ray, Transform, Vec2, Vec3};
use crate::sampling::Pcg32;
use glam::{DMat4, DVec3};

/// `n` partial spheres with random clips (some cut by height, some by azimuth, some both),
/// rotated, scaled (a third non-uniformly) and placed in `[0, 4]^3`.
fn partial_spheres_scene(rng: &mut Pcg32, n: usize) -> Vec<Primitive> {
    let mut f = || rng.next_f32();
    (0..n)
        .map(|k| {
            let r = 0.2 + 0.4 * f();
            let (a, b) = ((2.0 * f() - 1.0) * r, (2.0 * f() - 1.0) * r);
            let (lo, hi) = match k % 3 {
                0 => (-r, r),
                _ => (a.min(b) - 0.1 * r, a.max(b) + 0.1 * r),
            };
            let phi = if k % 3 == 1 {
                360.0
            } else {
                30.0 + 320.0 * f()
            };
            let s = PartialSphere::new(Vec3::ZERO, r, lo, hi, phi);
            let axis = DVec3::new(f() as f64 - 0.5, f() as f64 - 0.5, f() as f64 + 0.1);
            let scale = match k % 3 {
                2 => DVec3::new(0.5 + f() as f64, 0.5 + f() as f64, 0.5 + f() as f64),
                _ => DVec3::splat(0.5 + f() as f64),
            };
            let at = DVec3::new(f() as f64, f() as f64, f() as f64) * 4.0;
            let m = DMat4::from_translation(at)
                * DMat4::from_axis_angle(axis.normalize(), 7.0 * f() as f64)
                * DMat4::from_scale(scale);
            Primitive {
                geom: Geom::PartialSphere(s),
                to_world: Transform::from_matrix(m).expect("invertible"),
            }
        })
        .collect()
}

/// Rays at the scene: from outside toward surface points, from each sphere's centre (its
/// inside, or out through the opening), from outside through the centre (into the opening
/// where there is one), some with a finite `t_max`.
fn quadric_rays(rng: &mut Pcg32, prims: &[Primitive], n: usize) -> Vec<Ray> {
    (0..n)
        .map(|k| {
            let p = &prims[rng.next_u32() as usize % prims.len()];
            let centre = p.to_world.point(Vec3::ZERO);
            // Anywhere in [-1, 5]^3, around the scene's [0, 4]^3.
            let outside = |rng: &mut Pcg32| {
                Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 6.0 - 1.0
            };
            let mut ray = match k % 3 {
                0 => {
                    let (q, _) = p.sample_area(Vec2::new(rng.next_f32(), rng.next_f32()));
                    let o = outside(rng);
                    Ray::new(o, q - o)
                }
                1 => {
                    let d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5;
                    Ray::new(centre, d)
                }
                _ => {
                    let o = outside(rng);
                    Ray::new(o, centre - o)
                }
            };
            if k % 7 == 3 {
                ray.t_max = 0.2 + rng.next_f32();
            }
            ray
        })
        .collect()
}

/// Partial spheres: `A` against brute force on the nearest hit and on any hit, exactly.
pub(crate) fn partial_spheres<A: Accel>() {
    let mut rng = Pcg32::new(41, 5);
    let prims = partial_spheres_scene(&mut rng, 240);
    let bounds: Vec<Aabb> = prims.iter().map(Primitive::bounds).collect();
    let brute = BruteForce::build(&bounds);
    let acc = A::build(&bounds);
    assert_eq!(acc.bounds(), brute.bounds(), "partial spheres: bounds");
    let rays = quadric_rays(&mut rng, &prims, 4000);
    let mut seen = Seen::default();
    let mut inside = 0;
    for (i, ray) in rays.iter().enumerate() {
        let isect = |p: u32, t_max: f32| prims[p as usize].intersect(&Ray { t_max, ..*ray });
        let want = brute.closest(ray, isect);
        let got = acc.closest(ray, isect);
        match (want, got) {
            (None, None) => {}
            (Some((wp, wt, _)), Some((gp, gt, part))) => {
                assert!(
                    gt == wt,
                    "ray {i} {ray:?}: t {gt} (prim {gp}), want {wt} ({wp})"
                );
                if gp != wp {
                    let own = isect(gp, ray.t_max).map(|h| h.0);
                    assert_eq!(own, Some(wt), "ray {i}: tie prim {gp} has another t");
                }
                let s = prims[gp as usize].surface(ray, gt, part);
                inside += (s.n.dot(ray.dir) > 0.0) as usize;
                seen.hits += 1;
            }
            _ => panic!("ray {i} {ray:?}: got {got:?}, want {want:?}"),
        }
        let want_any = brute.any(ray, |p, t_max| isect(p, t_max).is_some());
        let got_any = acc.any(ray, |p, t_max| isect(p, t_max).is_some());
        assert_eq!(got_any, want_any, "ray {i} {ray:?}: any");
        seen.rays += 1;
    }
    // Meaningful: most rays hit, and many hits are insides seen through openings.
    assert!(
        seen.hits * 2 > seen.rays && inside > 300,
        "{seen:?}, {inside} inside"
    );
}
