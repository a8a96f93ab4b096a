use super::super::conformance;
use super::*;
use crate::math::Vec3;

conformance::suite!(KdTree, pathological_bytes = 256);

/// Walks the tree checking that children split their parent's cell and that every leaf
/// reference overlaps the leaf's cell; returns the maximum leaf depth.
fn check(
    t: &KdTree,
    bounds: &[Aabb],
    node: u32,
    cell: Aabb,
    depth: usize,
    seen: &mut [u32],
) -> usize {
    let n = t.nodes[node as usize];
    if n.is_leaf() {
        let first = n.word as usize;
        for &p in &t.prims[first..first + n.high() as usize] {
            let b = bounds[p as usize];
            let overlap = Aabb {
                min: b.min.max(cell.min),
                max: b.max.min(cell.max),
            };
            assert!(
                !overlap.is_empty(),
                "prim {p} referenced from a cell it misses"
            );
            seen[p as usize] += 1;
        }
        return depth;
    }
    let (axis, split) = (n.axis(), f32::from_bits(n.word));
    assert!(cell.min[axis] < split && split < cell.max[axis]);
    let (mut below, mut above) = (cell, cell);
    below.max[axis] = split;
    above.min[axis] = split;
    let d0 = check(t, bounds, node + 1, below, depth + 1, seen);
    let d1 = check(t, bounds, n.high(), above, depth + 1, seen);
    d0.max(d1)
}

#[test]
fn tree_is_well_formed_and_depth_bounded() {
    let mut rng = crate::sampling::Pcg32::new(9, 9);
    for n in [1usize, 2, 50, 3000] {
        let tris = conformance::soup(&mut rng, n, 0.02, 1.0);
        let bounds: Vec<Aabb> = tris.iter().map(|t| t.bounds()).collect();
        let t = KdTree::build(&bounds);
        let mut seen = vec![0; n];
        let depth = check(&t, &bounds, 0, t.bounds(), 0, &mut seen);
        assert!(
            seen.iter().all(|&s| s >= 1),
            "every primitive is in some leaf"
        );
        let limit = (8.0 + 1.3 * (n as f64).log2()).round() as usize;
        assert!(depth <= limit.min(MAX_DEPTH), "{depth} > {limit}");
        if n == 3000 {
            assert!(depth > 10, "SAH splits deep on a soup: {depth}");
            assert!(t.prims.len() < 4 * n, "{} references", t.prims.len());
        }
    }
}

#[test]
fn cuts_off_empty_space_around_a_lone_cluster() {
    // Clusters in two corners of a big box: the splits between them are empty-space cuts.
    let mut boxes = vec![Aabb::from_points(Vec3::splat(99.0), Vec3::splat(100.0)); 20];
    boxes.extend((0..200).map(|i| {
        let p = Vec3::splat(i as f32 * 0.004);
        Aabb::from_points(p, p + 0.01)
    }));
    let t = KdTree::build(&boxes);
    let root = t.nodes[0];
    assert!(!root.is_leaf());
    let ray = Ray::new(Vec3::new(50.0, 50.0, -1.0), Vec3::Z);
    let mut tests = 0;
    assert!(!t.any(&ray, |_, _| {
        tests += 1;
        false
    }));
    assert_eq!(tests, 0, "a ray through empty space tests nothing");
}
