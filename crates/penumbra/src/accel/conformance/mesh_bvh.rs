//! The production BVH (`MeshBvh`: the wide BVH over packed four-triangle leaves, which every
//! mesh of a scene and `penumbra trace` use) through the conformance suite's scene families,
//! by single rays and by every batch traversal, against brute force.
//!
//! The suite's box-only parts do not apply: `edge_cases`' invalid boxes and
//! `pathological_inputs` build structures over bare boxes, which a mesh never has (its boxes
//! come from its triangles, covered here by the degenerate layouts), and
//! `no_repeated_tests` counts calls of a primitive test that the mesh BVH makes inside its
//! leaves.

use super::{BruteForce, Seen};
use crate::geometry::{BatchTraversal, Hit, MeshBvh, Triangle, TriangleMesh, TriangleRay};
use crate::math::{Ray, Vec3};

/// Brute force's nearest hit (primitive, t) and occlusion for each ray.
fn brute_answers(tris: &[Triangle], rays: &[Ray]) -> Vec<(Option<(u32, f32)>, bool)> {
    let bounds: Vec<_> = tris.iter().map(Triangle::bounds).collect();
    let brute = BruteForce::build(&bounds);
    rays.iter()
        .map(|ray| {
            let pre = TriangleRay::new(ray);
            let isect = |p: u32, t_max: f32| {
                tris[p as usize]
                    .intersect(&pre, ray.t_min, t_max)
                    .map(|h| (h.0, ()))
            };
            let nearest = brute.closest(ray, isect).map(|(p, t, _)| (p, t));
            let any = brute.any(ray, |p, t_max| isect(p, t_max).is_some());
            (nearest, any)
        })
        .collect()
}

/// Whether `tolerant`ly or exactly `got` is `want`'s nearest hit: the same t (packets: within
/// a few ulps) and the same triangle or one hit at that t itself.
fn agrees(
    tris: &[Triangle],
    ray: &Ray,
    got: Option<Hit>,
    want: Option<(u32, f32)>,
    tolerant: bool,
) -> bool {
    let pre = TriangleRay::new(ray);
    let own_t = |p: u32| {
        tris[p as usize]
            .intersect(&pre, ray.t_min, ray.t_max)
            .map(|h| h.0)
    };
    match (got, want) {
        (None, None) => true,
        (Some(g), Some((wp, wt))) if !tolerant => {
            g.t == wt && (g.prim == wp || own_t(g.prim) == Some(wt))
        }
        (Some(g), Some((_, wt))) => {
            (g.t - wt).abs() <= wt.abs() * 4.0 * f32::EPSILON && own_t(g.prim) == Some(g.t)
        }
        _ => false,
    }
}

/// [`super::check`] for the mesh BVH: single rays and every [`BatchTraversal`] agree with
/// brute force, exactly but for packets' near ties (see [`BatchTraversal`]).
fn check_mesh_bvh(name: &str, tris: &[Triangle], rays: &[Ray]) -> Seen {
    check_built(name, tris, rays, MeshBvh::build)
}

/// [`check_mesh_bvh`] for the high-quality build (pre-split references, `bvh-hq`).
fn check_high_quality(name: &str, tris: &[Triangle], rays: &[Ray]) -> Seen {
    check_built(name, tris, rays, MeshBvh::build_high_quality)
}

fn check_built(
    name: &str,
    tris: &[Triangle],
    rays: &[Ray],
    build: fn(&TriangleMesh) -> MeshBvh,
) -> Seen {
    let positions: Vec<Vec3> = tris.iter().flat_map(|t| t.p).collect();
    let indices: Vec<[u32; 3]> = (0..tris.len() as u32)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    let bvh = build(&TriangleMesh::new(positions, indices).expect("indices in range"));
    let want = brute_answers(tris, rays);
    for (i, (ray, &(nearest, any))) in rays.iter().zip(&want).enumerate() {
        let got = bvh.intersect(ray);
        assert!(
            agrees(tris, ray, got, nearest, false),
            "{name}: single ray {i} {ray:?}: {got:?}, want {nearest:?}"
        );
        assert_eq!(
            bvh.occluded(ray),
            any,
            "{name}: single ray {i} {ray:?}: occluded"
        );
    }
    for mode in BatchTraversal::ALL {
        let tolerant = matches!(mode, BatchTraversal::Auto | BatchTraversal::Packets);
        let mut hits = vec![None; rays.len()];
        bvh.intersect_batch(rays, mode, &mut |i, h| hits[i] = Some(h));
        let mut blocked = vec![None; rays.len()];
        bvh.occluded_batch(rays, mode, &mut |i, b| blocked[i] = Some(b));
        for (i, ray) in rays.iter().enumerate() {
            let (nearest, any) = want[i];
            let got = hits[i].unwrap_or_else(|| panic!("{name}: {mode:?}: ray {i} unanswered"));
            assert!(
                agrees(tris, ray, got, nearest, tolerant),
                "{name}: {mode:?}: ray {i} {ray:?}: {got:?}, want {nearest:?}"
            );
            assert_eq!(
                blocked[i],
                Some(any),
                "{name}: {mode:?}: ray {i} {ray:?}: occluded"
            );
        }
    }
    Seen {
        rays: rays.len(),
        hits: want.iter().filter(|w| w.0.is_some()).count(),
    }
}

#[test]
fn random_soups() {
    super::soups_from(11, &mut check_mesh_bvh);
}

#[test]
fn closed_mesh() {
    super::mesh_from(5, &mut check_mesh_bvh);
}

#[test]
fn degenerate_layouts() {
    super::degenerate_from(17, &mut check_mesh_bvh);
}

#[test]
fn odd_and_far_rays() {
    super::odd_rays(&mut check_mesh_bvh);
}

#[test]
fn grazing_rays() {
    super::grazing_rays(&mut check_mesh_bvh);
}

/// Small meshes (streamed at the AVX2 level and above) and the sizes around their limit.
#[test]
fn small_meshes_around_the_stream_limit() {
    let mut rng = crate::sampling::Pcg32::new(41, 7);
    for n in [1usize, 4, 5, 12, 47, 48, 49, 64] {
        let tris = super::soup(&mut rng, n, 0.4, 1.0);
        let rays = super::rays(&mut rng, &tris, super::scene_box(&tris), 600);
        let seen = check_mesh_bvh(&format!("small mesh of {n}"), &tris, &rays);
        assert!(seen.hits * 5 > seen.rays, "small mesh of {n}: {seen:?}");
    }
}

/// The pre-split build through the same families: its references carry clipped boxes, which
/// must still hold every point of their triangle that a ray can hit.
#[test]
fn high_quality_build_on_every_family() {
    super::soups_from(11, &mut check_high_quality);
    super::mesh_from(5, &mut check_high_quality);
    super::degenerate_from(17, &mut check_high_quality);
    super::odd_rays(&mut check_high_quality);
    super::grazing_rays(&mut check_high_quality);
}

/// Rays from inside the room at points of its walls: a pre-split wall's pieces are boxes one
/// ulp thin, clipped with rounding, which must still hold every point a ray hits.
#[test]
fn pre_split_walls_keep_their_hits() {
    let mut rng = crate::sampling::Pcg32::new(43, 9);
    let tris = super::room(&mut rng);
    let walls = &tris[tris.len() - super::ROOM_WALLS..];
    let rays: Vec<Ray> = (0..4000)
        .map(|i| {
            let t = walls[i % walls.len()];
            let (mut u, mut v) = (rng.next_f32(), rng.next_f32());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let target = t.p[0] + (t.p[1] - t.p[0]) * u + (t.p[2] - t.p[0]) * v;
            let o = (super::rand3(&mut rng) - 0.5) * 1.2;
            Ray::new(o, target - o)
        })
        .collect();
    for (name, check) in [
        (
            "room walls, bvh",
            check_mesh_bvh as fn(&str, &[Triangle], &[Ray]) -> Seen,
        ),
        ("room walls, bvh-hq", check_high_quality),
    ] {
        let seen = check(name, &tris, &rays);
        assert!(seen.hits * 10 > seen.rays * 9, "{name}: {seen:?}");
    }
}
