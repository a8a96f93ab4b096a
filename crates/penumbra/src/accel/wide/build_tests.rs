//! Tests of the binary builder (`build.rs`).

use super::*;
use crate::sampling::Pcg32;

fn config() -> BuildConfig {
    BuildConfig {
        max_leaf: 8,
        block: 4,
        traversal_cost: 1.0,
    }
}

fn check(bvh: &BinaryBvh, slot: usize, seen: &mut [u32], depth: usize, max_depth: &mut usize) {
    *max_depth = (*max_depth).max(depth);
    match bvh.nodes[slot] {
        BinaryNode::Unused => panic!("reached an unused slot"),
        BinaryNode::Leaf {
            bounds,
            first,
            count,
        } => {
            assert!(count as usize <= 8 || depth >= SAH_DEPTH);
            for r in &bvh.refs[first as usize..(first + count) as usize] {
                assert_eq!(bounds.union(&r.aabb()), bounds);
                seen[r.id() as usize] += 1;
            }
        }
        BinaryNode::Inner {
            bounds,
            left,
            right,
            count,
        } => {
            let below = bvh.nodes[left as usize].count() + bvh.nodes[right as usize].count();
            assert_eq!(count, below, "inner count is its children's");
            for c in [left, right] {
                let cb = bvh.nodes[c as usize].bounds();
                assert_eq!(bounds.union(&cb), bounds, "child inside parent");
                check(bvh, c as usize, seen, depth + 1, max_depth);
            }
        }
    }
}

#[test]
fn each_primitive_once_boxes_nest_and_depth_is_bounded() {
    let mut rng = Pcg32::new(11, 0);
    for n in [1usize, 2, 5, 100, 20_000] {
        let boxes: Vec<Aabb> = (0..n)
            .map(|_| {
                let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 100.0;
                Aabb::from_points(c, c + Vec3::splat(rng.next_f32()))
            })
            .collect();
        let bvh = BinaryBvh::build(&boxes, config());
        let mut seen = vec![0; n];
        let mut depth = 0;
        check(&bvh, 0, &mut seen, 0, &mut depth);
        assert!(seen.iter().all(|&c| c == 1));
        assert!(depth < SAH_DEPTH + 33);
    }
}

#[test]
fn pathological_inputs_stay_bounded() {
    // Exponentially spaced boxes push SAH toward a list; identical boxes have no extent.
    let boxes: Vec<Aabb> = (0..2000)
        .map(|i| {
            let x = 1.01f32.powi(i);
            Aabb::from_points(Vec3::splat(x), Vec3::splat(x * 1.001))
        })
        .chain((0..500).map(|_| Aabb::from_points(Vec3::ZERO, Vec3::ONE)))
        .collect();
    let bvh = BinaryBvh::build(&boxes, config());
    let mut seen = vec![0; boxes.len()];
    let mut depth = 0;
    check(&bvh, 0, &mut seen, 0, &mut depth);
    assert!(seen.iter().all(|&c| c == 1));
    assert!(depth < SAH_DEPTH + 33, "depth {depth}");
}

#[test]
fn zeroed_slots_are_unused() {
    let slots = unused_slots(1000);
    assert_eq!(slots.len(), 1000);
    assert!(slots.iter().all(|s| matches!(s, BinaryNode::Unused)));
    assert!(unused_slots(0).is_empty());
}

#[test]
fn invalid_bounds_are_dropped() {
    let boxes = [
        Aabb::EMPTY,
        Aabb::from_points(Vec3::ZERO, Vec3::ONE),
        Aabb {
            min: Vec3::ZERO,
            max: Vec3::splat(f32::NAN),
        },
    ];
    let bvh = BinaryBvh::build(&boxes, config());
    assert_eq!(bvh.refs.len(), 1);
    assert_eq!(bvh.refs[0].id(), 1);
    assert!(BinaryBvh::build(&[], config()).nodes.is_empty());
}
