//! Test harness shared by every acceleration structure (the wide BVH, kd-tree, BSP, grid, octree;
//! the production mesh BVH in `mesh_bvh.rs`): builds each and [`BruteForce`] over the same
//! triangles (and, in `quadrics.rs`, partial spheres) and checks that every query agrees. [`suite`] declares the whole suite's tests
//! for one structure.
//!
//! Agreement is exact: the same nearest t to the bit, the same primitive or, on an exact tie
//! in t, one whose own t is that t, and the same `any` answer. Scenes are seeded
//! ([`Pcg32`]), so a failure names a reproducible ray.

use super::BruteForce;
use crate::geometry::{Triangle, TriangleRay};
use crate::math::{Aabb, Ray, Vec3};
use crate::sampling::Pcg32;

/// The whole suite as `#[test]`s for the structure `$t`, whose memory on the pathological
/// inputs must stay within `$bytes` bytes per primitive; written inside the structure's test
/// module as `conformance::suite!(Type, pathological_bytes = N);`.
macro_rules! suite {
    ($t:ty, pathological_bytes = $bytes:expr) => {
        #[test]
        fn matches_brute_force_on_random_soups() {
            $crate::accel::conformance::random_soups::<$t>();
        }

        #[test]
        fn matches_brute_force_on_a_closed_mesh() {
            $crate::accel::conformance::closed_mesh::<$t>();
        }

        #[test]
        fn matches_brute_force_on_degenerate_layouts() {
            $crate::accel::conformance::degenerate_layouts::<$t>();
        }

        #[test]
        fn matches_brute_force_on_partial_spheres() {
            $crate::accel::conformance::partial_spheres::<$t>();
        }

        #[test]
        fn handles_edge_cases() {
            $crate::accel::conformance::edge_cases::<$t>();
        }

        #[test]
        fn never_tests_a_primitive_twice() {
            $crate::accel::conformance::no_repeated_tests::<$t>();
        }

        #[test]
        #[ignore = "slow: many more seeds"]
        fn stress_matches_brute_force() {
            $crate::accel::conformance::stress::<$t>(40);
        }

        #[test]
        fn pathological_inputs_stay_bounded() {
            $crate::accel::conformance::pathological_inputs::<$t>($bytes);
        }
    };
}
pub(crate) use suite;

/// The interface every structure shares, so that one harness checks them all.
pub(crate) trait Accel: Sized {
    fn build(bounds: &[Aabb]) -> Self;
    /// Builds over triangles: by default over their bounds alone; a structure that uses the
    /// vertices (the BSP's planes) overrides it.
    fn build_triangles(tris: &[Triangle]) -> Self {
        Self::build(&bounds_of(tris))
    }
    fn bounds(&self) -> Aabb;
    fn closest<H: Copy>(
        &self,
        ray: &Ray,
        test: impl FnMut(u32, f32) -> Option<(f32, H)>,
    ) -> Option<(u32, f32, H)>;
    fn any(&self, ray: &Ray, test: impl FnMut(u32, f32) -> bool) -> bool;
    fn memory_bytes(&self) -> usize;
}

macro_rules! impl_accel {
    ($($t:ty: $mem:expr),*) => {$(
        impl Accel for $t {
            fn build(bounds: &[Aabb]) -> Self {
                <$t>::build(bounds)
            }
            fn bounds(&self) -> Aabb {
                <$t>::bounds(self)
            }
            fn closest<H: Copy>(
                &self,
                ray: &Ray,
                test: impl FnMut(u32, f32) -> Option<(f32, H)>,
            ) -> Option<(u32, f32, H)> {
                <$t>::closest(self, ray, test)
            }
            fn any(&self, ray: &Ray, test: impl FnMut(u32, f32) -> bool) -> bool {
                <$t>::any(self, ray, test)
            }
            fn memory_bytes(&self) -> usize {
                let bytes: fn(&$t) -> usize = $mem;
                bytes(self)
            }
        }
    )*};
}

impl_accel!(
    BruteForce: BruteForce::memory_bytes,
    super::kdtree::KdTree: super::kdtree::KdTree::memory_bytes,
    super::grid::UniformGrid: super::grid::UniformGrid::memory_bytes,
    super::octree::Octree: super::octree::Octree::memory_bytes,
    super::WideBvh: super::WideBvh::memory_bytes
);

mod mesh_bvh;
mod quadrics;
mod scenes;
pub(crate) use quadrics::partial_spheres;
pub(crate) use scenes::*;

/// What a run of [`check`] saw, to make sure the rays were meaningful.
#[derive(Debug, Default)]
pub(crate) struct Seen {
    pub rays: usize,
    pub hits: usize,
}

/// Builds `A` and brute force over `tris` and asserts they agree on every ray.
pub(crate) fn check<A: Accel>(name: &str, tris: &[Triangle], rays: &[Ray]) -> Seen {
    let bounds = bounds_of(tris);
    let brute = BruteForce::build(&bounds);
    let acc = A::build_triangles(tris);
    assert_eq!(acc.bounds(), brute.bounds(), "{name}: bounds");
    let mut seen = Seen::default();
    for (i, ray) in rays.iter().enumerate() {
        let pre = TriangleRay::new(ray);
        let isect = |p: u32, t_max: f32| {
            tris[p as usize]
                .intersect(&pre, ray.t_min, t_max)
                .map(|(t, u, v)| (t, (u, v)))
        };
        let want = brute.closest(ray, isect);
        let got = acc.closest(ray, isect);
        match (want, got) {
            (None, None) => {}
            (Some((wp, wt, _)), Some((gp, gt, _))) => {
                assert!(
                    gt == wt,
                    "{name}: ray {i} {ray:?}: t {gt} (prim {gp}), want {wt} (prim {wp})"
                );
                if gp != wp {
                    let own = isect(gp, ray.t_max).map(|h| h.0);
                    assert_eq!(
                        own,
                        Some(wt),
                        "{name}: ray {i}: tie prim {gp} has another t"
                    );
                }
                seen.hits += 1;
            }
            _ => panic!("{name}: ray {i} {ray:?}: got {got:?}, want {want:?}"),
        }
        let want_any = brute.any(ray, |p, t_max| isect(p, t_max).is_some());
        let got_any = acc.any(ray, |p, t_max| isect(p, t_max).is_some());
        assert_eq!(got_any, want_any, "{name}: ray {i} {ray:?}: any");
        seen.rays += 1;
    }
    seen
}

/// A check of one scene: a structure built over `tris` against brute force on `rays` ([`check`]
/// for an [`Accel`]; `mesh_bvh.rs` for the production mesh BVH).
pub(crate) type Check<'a> = &'a mut dyn FnMut(&str, &[Triangle], &[Ray]) -> Seen;

/// Random soups: sparse, dense, and large triangles far from the origin, with few misses.
pub(crate) fn random_soups<A: Accel>() {
    soups_from(11, &mut check::<A>);
}

fn soups_from(seed: u64, check: Check) {
    let mut rng = Pcg32::new(seed, 1);
    for (n, size, extent, offset) in [
        (1usize, 0.3f32, 1.0f32, 0.0f32),
        (7, 0.3, 1.0, 0.0),
        (300, 0.05, 1.0, 0.0),
        (1500, 0.1, 2.0, -1.0),
        (800, 0.5, 1.0, 0.0),
        (600, 0.01, 1.0, 1e4),
    ] {
        let mut tris = soup(&mut rng, n, size, extent);
        for t in &mut tris {
            t.p = t.p.map(|p| p + offset);
        }
        let rays = rays(&mut rng, &tris, scene_box(&tris), 1200);
        let seen = check(&format!("soup {n}"), &tris, &rays);
        assert!(
            seen.hits * 4 > seen.rays,
            "soup {n}: only {} hits",
            seen.hits
        );
    }
}

/// The closed mesh: every ray from inside must hit, and agree.
pub(crate) fn closed_mesh<A: Accel>() {
    mesh_from(5, &mut check::<A>);
}

fn mesh_from(seed: u64, check: Check) {
    let mut rng = Pcg32::new(seed, 2);
    let tris = bumpy_sphere(14);
    let mut rays = rays(&mut rng, &tris, scene_box(&tris), 1500);
    // From well inside, in every direction: a closed mesh is always hit.
    rays.extend((0..300).map(|_| Ray::new((rand3(&mut rng) - 0.5) * 0.6, rand3(&mut rng) - 0.5)));
    let seen = check("sphere", &tris, &rays);
    assert!(seen.hits >= 300 && seen.hits * 2 > seen.rays, "{seen:?}");
}

/// Degenerate layouts (see [`degenerate_scenes`]).
pub(crate) fn degenerate_layouts<A: Accel>() {
    degenerate_from(17, &mut check::<A>);
}

fn degenerate_from(seed: u64, check: Check) {
    let mut rng = Pcg32::new(seed, 3);
    for (name, tris, region) in degenerate_scenes(&mut rng) {
        let rays = rays(&mut rng, &tris, region, 1000);
        let seen = check(name, &tris, &rays);
        assert!(seen.hits * 5 > seen.rays, "{name}: {seen:?}");
    }
}

/// The three scene families over `seeds` more seeds: too slow for every run, for after
/// changes to a traversal (`cargo test --lib accel:: -- --ignored`).
pub(crate) fn stress<A: Accel>(seeds: u64) {
    for seed in 1000..1000 + seeds {
        soups_from(seed, &mut check::<A>);
        mesh_from(seed, &mut check::<A>);
        degenerate_from(seed, &mut check::<A>);
    }
}

/// Empty input, invalid bounds, a single primitive, a zero direction, huge coordinates.
pub(crate) fn edge_cases<A: Accel>() {
    let ray = Ray::new(Vec3::new(0.2, 0.2, -1.0), Vec3::Z);
    let empty = A::build(&[]);
    assert!(empty.bounds().is_empty());
    assert!(empty.closest(&ray, |_, _| Some((1.0, ()))).is_none());
    assert!(!empty.any(&ray, |_, _| true));

    // Only primitive 3 has valid bounds: nothing else may be tested.
    let nan = Aabb {
        min: Vec3::splat(f32::NAN),
        max: Vec3::ONE,
    };
    let inf = Aabb::from_points(Vec3::ZERO, Vec3::splat(f32::INFINITY));
    let one = Aabb::from_points(Vec3::ZERO, Vec3::ONE);
    let acc = A::build(&[Aabb::EMPTY, nan, inf, one]);
    assert_eq!(acc.bounds(), one);
    let hit = acc.closest(&ray, |p, t_max| {
        assert_eq!(p, 3);
        (1.0 < t_max).then_some((1.0, 'x'))
    });
    assert_eq!(hit, Some((3, 1.0, 'x')));
    assert!(acc.any(&ray, |p, _| p == 3));
    assert!(!acc.any(&Ray::segment(ray.origin, ray.dir, 0.5), |_, _| false));

    odd_rays(&mut check::<A>);

    // Huge coordinates: must not panic (the triangle test itself overflows here).
    let mut rng = Pcg32::new(24, 4);
    for s in [1e18f32, 1e30, 3e38] {
        let big: Vec<Triangle> = soup(&mut rng, 40, 0.4, 1.0)
            .into_iter()
            .map(|t| Triangle {
                p: t.p.map(|p| (p - 0.5) * s),
            })
            .collect();
        let bounds = bounds_of(&big);
        let acc = A::build(&bounds);
        for _ in 0..40 {
            let ray = Ray::new((rand3(&mut rng) - 0.5) * s, rand3(&mut rng) - 0.5);
            let pre = TriangleRay::new(&ray);
            let isect = |p: u32, t_max: f32| {
                big[p as usize]
                    .intersect(&pre, ray.t_min, t_max)
                    .map(|h| (h.0, ()))
            };
            acc.closest(&ray, isect);
            acc.any(&ray, |p, t| isect(p, t).is_some());
        }
    }
    grazing_rays(&mut check::<A>);
}

/// Zero, tiny and denormal directions, empty ranges, origins far out; then triangles far from
/// the origin and large, which must agree exactly.
pub(crate) fn odd_rays(check: Check) {
    let mut rng = Pcg32::new(23, 4);
    let tris = soup(&mut rng, 50, 0.2, 1.0);
    let mut odd = vec![
        Ray::new(Vec3::splat(0.5), Vec3::ZERO),
        Ray::new(Vec3::splat(0.5), Vec3::new(0.0, 0.0, -0.0)),
        Ray::new(Vec3::splat(0.5), Vec3::new(1e-30, 0.0, 1e-38)),
        Ray::new(Vec3::new(0.5, 0.5, 0.0), Vec3::new(0.0, 0.0, 1e-39)),
        Ray::segment(Vec3::splat(0.5), Vec3::ONE, 0.0),
        Ray::new(Vec3::splat(1e30), -Vec3::ONE),
    ];
    odd.extend((0..50).map(|_| Ray::new(rand3(&mut rng) * 1e3, rand3(&mut rng) - 0.5)));
    check("edge rays", &tris, &odd);

    let far: Vec<Triangle> = soup(&mut rng, 200, 0.02, 1.0)
        .into_iter()
        .map(|t| Triangle {
            p: t.p.map(|p| p * 1e6 - 3e6),
        })
        .collect();
    let rays = rays(&mut rng, &far, scene_box(&far), 300);
    check("far and large", &far, &rays);
}

/// Rays that lie in the faces of boxes ([`face_plane_rays`] through a lattice of cubes), which
/// meet other cubes on their edges and faces.
pub(crate) fn grazing_rays(check: Check) {
    let seen = check("grazing rays", &cube_lattice(27), &face_plane_rays());
    assert!(
        seen.hits * 3 > seen.rays,
        "a third of the grazing rays hit: {seen:?}"
    );
}

/// With fewer primitives than mailbox slots no primitive may be tested twice in one query.
pub(crate) fn no_repeated_tests<A: Accel>() {
    let mut rng = Pcg32::new(29, 5);
    // Large triangles, so each spans many cells.
    let tris = soup(&mut rng, 60, 0.6, 1.0);
    let acc = A::build_triangles(&tris);
    for ray in rays(&mut rng, &tris, scene_box(&tris), 500) {
        let pre = TriangleRay::new(&ray);
        let mut count = [0u8; 64];
        acc.closest(&ray, |p, t_max| {
            count[p as usize] += 1;
            tris[p as usize]
                .intersect(&pre, ray.t_min, t_max)
                .map(|h| (h.0, ()))
        });
        assert!(
            count.iter().all(|&c| c <= 1),
            "closest repeated a test: {ray:?}"
        );
        let mut count = [0u8; 64];
        acc.any(&ray, |p, _| {
            count[p as usize] += 1;
            false
        });
        assert!(
            count.iter().all(|&c| c <= 1),
            "any repeated a test: {ray:?}"
        );
    }
}

/// Pathological inputs must build quickly into bounded memory: `max_bytes_per_prim` bounds
/// `memory_bytes / N`. Returns the bytes used by each input, for reporting.
pub(crate) fn pathological_inputs<A: Accel>(max_bytes_per_prim: usize) -> Vec<usize> {
    let mut rng = Pcg32::new(31, 6);
    let unit = Aabb::from_points(Vec3::ZERO, Vec3::ONE);
    let mut inputs: Vec<Vec<Aabb>> = vec![vec![unit; 4000]];
    // Huge overlapping boxes over many small ones: splitting copies every huge box.
    let mut mixed: Vec<Aabb> = (0..2000)
        .map(|_| {
            let e = rand3(&mut rng) * 100.0 + 50.0;
            Aabb::from_points(-e, e)
        })
        .collect();
    mixed.extend((0..2000).map(|_| {
        let c = rand3(&mut rng) * 10.0;
        Aabb::from_points(c, c + 0.01)
    }));
    inputs.push(mixed);
    // Zero-thickness boxes: points, segments, and a plane of coincident ones.
    inputs.push(
        (0..3000)
            .map(|i| {
                let p = Vec3::new((i % 7) as f32, 0.0, 0.0);
                Aabb::from_points(p, p + Vec3::new(0.0, (i % 3) as f32, 0.0))
            })
            .collect(),
    );
    let mut used = Vec::new();
    for bounds in inputs {
        let acc = A::build(&bounds);
        let bytes = acc.memory_bytes();
        assert!(
            bytes <= max_bytes_per_prim * bounds.len(),
            "{bytes} bytes for {} primitives",
            bounds.len()
        );
        // Still answers: a ray through everything visits every primitive.
        let ray = Ray::new(Vec3::new(-500.0, 0.3, 0.3), Vec3::X);
        let mut hit = vec![false; bounds.len()];
        acc.any(&ray, |p, _| {
            hit[p as usize] = true;
            false
        });
        let want =
            (0..bounds.len()).filter(|&i| bounds[i].intersect(&ray, Vec3::X.recip()).is_some());
        assert!(
            want.into_iter().all(|i| hit[i]),
            "a primitive on the ray was not tested"
        );
        used.push(bytes);
    }
    used
}

/// Build time, memory and single-thread closest-hit rate of each structure on 100k random
/// triangles and a 100k-triangle closed mesh, against [`super::WideBvh`] and brute force. A
/// measurement, not a test: `cargo test --release -p penumbra --lib measure -- --ignored
/// --nocapture`.
#[test]
#[ignore = "measurement; run in release"]
fn measure() {
    use std::time::Instant;
    /// Builds `A`, prints build time and memory, and returns a pass over `rays` (hit count).
    fn prepare<'a, A: Accel + 'a>(
        name: &str,
        tris: &'a [Triangle],
        rays: &'a [Ray],
    ) -> Box<dyn Fn() -> usize + 'a> {
        let start = Instant::now();
        let acc = A::build(&bounds_of(tris));
        let build = start.elapsed().as_secs_f64();
        let mib = acc.memory_bytes() as f64 / (1 << 20) as f64;
        println!("{name:>8}: build {build:7.3} s  {mib:7.2} MiB");
        Box::new(move || {
            rays.iter()
                .filter(|ray| {
                    let pre = TriangleRay::new(ray);
                    acc.closest(ray, |p, t_max| {
                        tris[p as usize]
                            .intersect(&pre, ray.t_min, t_max)
                            .map(|h| (h.0, ()))
                    })
                    .is_some()
                })
                .count()
        })
    }
    let mut rng = Pcg32::new(1, 1);
    let soup = soup(&mut rng, 100_000, 0.01, 1.0);
    let sphere = bumpy_sphere(112);
    for (name, tris) in [("soup", soup), ("sphere", sphere)] {
        let region = scene_box(&tris);
        // Camera-like rays from outside towards random points of the scene, and rays from
        // inside in random directions.
        let rays: Vec<Ray> = (0..100_000)
            .map(|i| {
                let c = region.center();
                let h = region.diagonal() * 0.5;
                let target = c + (rand3(&mut rng) * 2.0 - 1.0) * h;
                let o = if i % 2 == 0 {
                    c + Vec3::new(0.3, 0.5, 3.0) * h.max_element() + (rand3(&mut rng) - 0.5) * 0.2
                } else {
                    c + (rand3(&mut rng) - 0.5) * h
                };
                Ray::new(o, target - o)
            })
            .collect();
        println!("{name}: {} triangles, {} rays", tris.len(), rays.len());
        let passes = [
            (
                "brute",
                prepare::<BruteForce>("brute", &tris, &rays[..200]),
                200,
            ),
            (
                "bvh",
                prepare::<super::WideBvh>("bvh", &tris, &rays),
                rays.len(),
            ),
            (
                "kdtree",
                prepare::<super::kdtree::KdTree>("kdtree", &tris, &rays),
                rays.len(),
            ),
            (
                "grid",
                prepare::<super::grid::UniformGrid>("grid", &tris, &rays),
                rays.len(),
            ),
            (
                "octree",
                prepare::<super::octree::Octree>("octree", &tris, &rays),
                rays.len(),
            ),
        ];
        // Interleaved, best of five: the machine is shared, and load drifts.
        let mut best = [f64::INFINITY; 5];
        let mut hits = [0; 5];
        for _ in 0..5 {
            for (i, (_, pass, _)) in passes.iter().enumerate() {
                let start = Instant::now();
                hits[i] = pass();
                best[i] = best[i].min(start.elapsed().as_secs_f64());
            }
        }
        for (i, (name, _, n)) in passes.iter().enumerate() {
            let rate = *n as f64 / best[i];
            println!("{name:>8}: {rate:9.0} rays/s  ({} hits of {n})", hits[i]);
        }
    }
}
