use super::super::conformance::{self, Accel};
use super::plane::Plane;
use super::*;
use crate::geometry::Triangle;
use glam::DVec3;

/// The BSP built by one strategy, as the conformance suite's structure: over triangles it
/// gets their vertices, as a mesh's BSP does.
macro_rules! strategy {
    ($($name:ident: $split:expr),*) => {$(
        struct $name(Bsp);

        impl Accel for $name {
            fn build(bounds: &[Aabb]) -> Self {
                $name(Bsp::build(bounds, None, $split))
            }
            fn build_triangles(tris: &[Triangle]) -> Self {
                let verts: Vec<[Vec3; 3]> = tris.iter().map(|t| t.p).collect();
                $name(Bsp::build(&conformance::bounds_of(tris), Some(&verts), $split))
            }
            fn bounds(&self) -> Aabb {
                self.0.bounds()
            }
            fn closest<H: Copy>(
                &self,
                ray: &Ray,
                test: impl FnMut(u32, f32) -> Option<(f32, H)>,
            ) -> Option<(u32, f32, H)> {
                self.0.closest(ray, test)
            }
            fn any(&self, ray: &Ray, test: impl FnMut(u32, f32) -> bool) -> bool {
                self.0.any(ray, test)
            }
            fn memory_bytes(&self) -> usize {
                self.0.memory_bytes()
            }
        }
    )*};
}

strategy!(BestBsp: BspSplit::Best, RandomBsp: BspSplit::RandomPolygon);

mod best {
    use super::BestBsp;
    crate::accel::conformance::suite!(BestBsp, pathological_bytes = 256);
}

mod random_polygon {
    use super::RandomBsp;
    crate::accel::conformance::suite!(RandomBsp, pathological_bytes = 256);
}

/// Signed distances of a primitive's points (its vertices, or its box's corners) from the
/// node's plane, in f64 without any tolerance: independent of the build's side test.
fn distances(node: &BspNode, prim: u32, bounds: &[Aabb], tris: Option<&[[Vec3; 3]]>) -> Vec<f64> {
    let n = Vec3::from_array(node.n).as_dvec3();
    let points: Vec<Vec3> = match tris {
        Some(t) => t[prim as usize].to_vec(),
        None => {
            let b = bounds[prim as usize];
            (0..8)
                .map(|i| {
                    Vec3::new(
                        [b.min.x, b.max.x][i & 1],
                        [b.min.y, b.max.y][(i >> 1) & 1],
                        [b.min.z, b.max.z][i >> 2],
                    )
                })
                .collect()
        }
    };
    points
        .iter()
        .map(|p| n.dot(p.as_dvec3()) - node.d as f64)
        .collect()
}

/// Walks the tree below `node` with the primitives that must reach it (`needed`): every one
/// with a point behind (or in) a plane must be in the subtree behind, every one with a point
/// in front (or in) in the subtree in front, and each leaf must hold all that reach it.
/// Returns the deepest leaf's depth.
fn check(
    t: &Bsp,
    bounds: &[Aabb],
    tris: Option<&[[Vec3; 3]]>,
    node: u32,
    needed: Vec<u32>,
    depth: usize,
) -> usize {
    let n = t.nodes[node as usize];
    if n.is_leaf() {
        let first = n.link as usize;
        let held = &t.prims[first..first + n.count as usize];
        for p in needed {
            assert!(
                held.contains(&p),
                "prim {p} cannot be reached at depth {depth}"
            );
        }
        return depth;
    }
    let (mut back, mut front) = (Vec::new(), Vec::new());
    for p in needed {
        let s = distances(&n, p, bounds, tris);
        if s.iter().any(|&s| s <= 0.0) {
            back.push(p);
        }
        if s.iter().any(|&s| s >= 0.0) {
            front.push(p);
        }
    }
    let d0 = check(t, bounds, tris, node + 1, back, depth + 1);
    let d1 = check(t, bounds, tris, n.link, front, depth + 1);
    d0.max(d1)
}

/// A scene's triangles, their vertices and bounds.
fn scene(tris: &[Triangle]) -> (Vec<[Vec3; 3]>, Vec<Aabb>) {
    (
        tris.iter().map(|t| t.p).collect(),
        conformance::bounds_of(tris),
    )
}

#[test]
fn every_primitive_is_reachable_and_depth_is_bounded() {
    let mut rng = crate::sampling::Pcg32::new(9, 9);
    let mut scenes: Vec<Vec<Triangle>> = [1usize, 2, 50, 3000]
        .iter()
        .map(|&n| conformance::soup(&mut rng, n, 0.02, 1.0))
        .collect();
    scenes.push(conformance::bumpy_sphere(14));
    scenes.extend(
        conformance::degenerate_scenes(&mut rng)
            .into_iter()
            .map(|s| s.1),
    );
    for tris in &scenes {
        let (verts, bounds) = scene(tris);
        let all: Vec<u32> = (0..tris.len() as u32).collect();
        let limit = ((8.0 + 1.3 * (tris.len() as f64).log2()).round() as usize).min(MAX_DEPTH);
        for split in BspSplit::ALL {
            for verts in [Some(&verts[..]), None] {
                let t = Bsp::build(&bounds, verts, split);
                let depth = check(&t, &bounds, verts, 0, all.clone(), 0);
                assert!(depth <= limit, "{split:?}: depth {depth} > {limit}");
                if tris.len() >= 3000 {
                    assert!(depth > 8, "{split:?}: splits deep on a soup: {depth}");
                    assert!(
                        t.prims.len() <= 16 * tris.len(),
                        "{} references",
                        t.prims.len()
                    );
                }
            }
        }
    }
}

/// The tree's shape as plain numbers, to compare builds bit for bit.
fn shape(t: &Bsp) -> (Vec<[u32; 6]>, Vec<u32>) {
    let nodes = t
        .nodes
        .iter()
        .map(|n| {
            let [x, y, z] = n.n.map(f32::to_bits);
            [x, y, z, n.d.to_bits(), n.link, n.count]
        })
        .collect();
    (nodes, t.prims.clone())
}

#[test]
fn random_polygon_builds_are_reproducible_for_a_seed() {
    let mut rng = crate::sampling::Pcg32::new(4, 4);
    let tris = conformance::soup(&mut rng, 2000, 0.05, 1.0);
    let (verts, bounds) = scene(&tris);
    let build = |seed| Bsp::build_seeded(&bounds, Some(&verts), BspSplit::RandomPolygon, seed);
    assert_eq!(shape(&build(7)), shape(&build(7)));
    assert_eq!(
        shape(&build(DEFAULT_SEED)),
        shape(&Bsp::build(&bounds, Some(&verts), BspSplit::RandomPolygon))
    );
    assert_ne!(shape(&build(7)), shape(&build(8)), "the seed matters");
}

#[test]
fn random_polygon_splits_on_primitives_own_planes() {
    let mut rng = crate::sampling::Pcg32::new(5, 5);
    let tris = conformance::soup(&mut rng, 500, 0.1, 1.0);
    let (verts, bounds) = scene(&tris);
    let own: Vec<Plane> = verts.iter().filter_map(Plane::of_triangle).collect();
    let t = Bsp::build(&bounds, Some(&verts), BspSplit::RandomPolygon);
    let interior: Vec<&BspNode> = t.nodes.iter().filter(|n| !n.is_leaf()).collect();
    assert!(interior.len() > 50, "{} interior nodes", interior.len());
    for n in interior {
        let p = Plane {
            n: Vec3::from_array(n.n),
            d: n.d,
        };
        assert!(own.contains(&p), "{p:?} is no triangle's plane");
    }
}

#[test]
fn best_split_uses_oblique_planes_and_beats_random_on_a_sphere() {
    let tris = conformance::bumpy_sphere(40);
    let (verts, bounds) = scene(&tris);
    let best = Bsp::build(&bounds, Some(&verts), BspSplit::Best);
    let oblique = best
        .nodes
        .iter()
        .filter(|n| !n.is_leaf() && n.n.iter().filter(|&&c| c != 0.0).count() > 1)
        .count();
    assert!(oblique > 0, "only axis planes chosen");
    // Primitive tests per ray, the cost both strategies aim at: the SAH choice does fewer.
    let mut rng = crate::sampling::Pcg32::new(6, 6);
    let rays = conformance::rays(&mut rng, &tris, conformance::scene_box(&tris), 2000);
    let random = Bsp::build(&bounds, Some(&verts), BspSplit::RandomPolygon);
    let tests = |t: &Bsp| {
        let mut count = 0usize;
        for ray in &rays {
            let pre = crate::geometry::TriangleRay::new(ray);
            t.closest(ray, |p, t_max| {
                count += 1;
                tris[p as usize]
                    .intersect(&pre, ray.t_min, t_max)
                    .map(|h| (h.0, ()))
            });
        }
        count
    };
    let (b, r) = (tests(&best), tests(&random));
    assert!(b < r, "best {b} tests, random {r}");
}

#[test]
fn box_primitives_fall_back_to_planes_through_their_centres() {
    // Boxes along a diagonal: any plane through a centre with a fallback orientation.
    let bounds: Vec<Aabb> = (0..200)
        .map(|i| {
            let c = Vec3::splat(i as f32 * 0.01);
            Aabb::from_points(c - 0.002, c + 0.002)
        })
        .collect();
    let t = Bsp::build(&bounds, None, BspSplit::RandomPolygon);
    let centres: Vec<DVec3> = bounds.iter().map(|b| b.center().as_dvec3()).collect();
    let mut interior = 0;
    for n in t.nodes.iter().filter(|n| !n.is_leaf()) {
        interior += 1;
        let normal = Vec3::from_array(n.n).as_dvec3();
        let on_plane = centres
            .iter()
            .any(|c| (normal.dot(*c) - n.d as f64).abs() < 1e-6);
        assert!(on_plane, "plane {n:?} passes through no centre");
    }
    assert!(interior > 10);
}

/// A closest-hit query over a primitive test returning t (for [`bsp_shape`]).
type ClosestBy<'a> = dyn Fn(&Ray, &mut dyn FnMut(u32, f32) -> Option<f32>) + 'a;

/// Tree shape and primitive tests per ray of both strategies, beside the kd-tree's tests, on
/// a 100k-triangle closed mesh: machine-independent figures for the benchmark log. A
/// measurement, not a test: `cargo test --release -p penumbra --lib bsp_shape -- --ignored
/// --nocapture`.
#[test]
#[ignore = "measurement; run in release"]
fn bsp_shape() {
    let tris = conformance::bumpy_sphere(112);
    let (verts, bounds) = scene(&tris);
    let mut rng = crate::sampling::Pcg32::new(8, 8);
    let rays = conformance::rays(&mut rng, &tris, conformance::scene_box(&tris), 20_000);
    let tests_per_ray = |closest: &ClosestBy| {
        let mut count = 0usize;
        for ray in &rays {
            let pre = crate::geometry::TriangleRay::new(ray);
            closest(ray, &mut |p, t_max| {
                count += 1;
                tris[p as usize]
                    .intersect(&pre, ray.t_min, t_max)
                    .map(|h| h.0)
            });
        }
        count as f64 / rays.len() as f64
    };
    let kd = super::super::KdTree::build(&bounds);
    let kd_tests = tests_per_ray(&|ray, test| {
        kd.closest(ray, |p, t| test(p, t).map(|t| (t, ())));
    });
    println!(
        "{} triangles, {} rays; kdtree: {kd_tests:.1} tests/ray",
        tris.len(),
        rays.len()
    );
    for split in BspSplit::ALL {
        let t = Bsp::build(&bounds, Some(&verts), split);
        let leaves: Vec<u32> = t
            .nodes
            .iter()
            .filter(|n| n.is_leaf())
            .map(|n| n.count)
            .collect();
        let depth = check(&t, &bounds, Some(&verts), 0, Vec::new(), 0);
        let tests = tests_per_ray(&|ray, test| {
            t.closest(ray, |p, tm| test(p, tm).map(|t| (t, ())));
        });
        println!(
            "{split:?}: {} nodes, {} leaves ({} empty), max leaf {}, {:.2} refs/tri, depth {depth}, {tests:.1} tests/ray",
            t.nodes.len(),
            leaves.len(),
            leaves.iter().filter(|&&c| c == 0).count(),
            leaves.iter().max().unwrap(),
            t.prims.len() as f64 / tris.len() as f64,
        );
    }
}
