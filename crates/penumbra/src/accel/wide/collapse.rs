//! Collapsing the binary tree into 8-wide nodes: each wide node takes a binary node's
//! children and repeatedly opens the inner child of largest surface area until it has eight
//! (the greedy rule of Wald et al. 2008 and Embree's BVH8 builder).

use super::build::{BinaryBvh, BinaryNode, PrimRef};
use super::node::{ChildWord, WideNode, WIDTH};
use crate::math::Aabb;

/// Builds wide nodes in depth-first order; `emit_leaf(refs)` stores a binary leaf's
/// primitives in the caller's leaf array and returns (first item, item count).
pub fn collapse(
    bin: &BinaryBvh,
    emit_leaf: &mut impl FnMut(&[PrimRef]) -> (u32, u32),
) -> (Vec<WideNode>, ChildWord) {
    let mut nodes = Vec::new();
    if bin.nodes.is_empty() {
        return (nodes, ChildWord::EMPTY);
    }
    let root = child_word(bin, 0, &mut nodes, emit_leaf);
    (nodes, root)
}

fn child_word(
    bin: &BinaryBvh,
    slot: u32,
    nodes: &mut Vec<WideNode>,
    emit_leaf: &mut impl FnMut(&[PrimRef]) -> (u32, u32),
) -> ChildWord {
    match bin.nodes[slot as usize] {
        BinaryNode::Leaf { first, count, .. } => {
            let (f, c) = emit_leaf(&bin.refs[first as usize..(first + count) as usize]);
            ChildWord::leaf(f, c)
        }
        BinaryNode::Inner { left, right, .. } => {
            let mut kids: Vec<u32> = vec![left, right];
            while kids.len() < WIDTH {
                // Open the largest inner child: it is the one most rays would enter.
                let best = kids
                    .iter()
                    .enumerate()
                    .filter(|(_, &k)| matches!(bin.nodes[k as usize], BinaryNode::Inner { .. }))
                    .max_by(|a, b| {
                        let aa = bin.nodes[*a.1 as usize].bounds().area();
                        let bb = bin.nodes[*b.1 as usize].bounds().area();
                        aa.total_cmp(&bb)
                    })
                    .map(|(i, _)| i);
                let Some(i) = best else { break };
                let BinaryNode::Inner { left, right, .. } = bin.nodes[kids[i] as usize] else {
                    unreachable!("filtered to inner nodes")
                };
                kids[i] = left;
                kids.push(right);
            }
            let index = nodes.len();
            nodes.push(WideNode::EMPTY);
            let mut node = WideNode::EMPTY;
            for (i, &k) in kids.iter().enumerate() {
                let b: Aabb = bin.nodes[k as usize].bounds();
                let w = child_word(bin, k, nodes, emit_leaf);
                node.set(i, &b, w);
            }
            nodes[index] = node;
            ChildWord::inner(index as u32)
        }
        BinaryNode::Unused => unreachable!("the tree only links used slots"),
    }
}
