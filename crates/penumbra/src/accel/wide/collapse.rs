//! Collapsing the binary tree into 8-wide nodes: each wide node takes a binary node's
//! children and repeatedly opens the inner child of largest surface area until it has eight
//! (the greedy rule of Wald et al. 2008 and Embree's BVH8 builder).
//!
//! Large subtrees are collapsed in parallel, each into arrays of its own, which are then
//! appended in child order with their indices shifted: the result is the depth-first layout
//! of a sequential collapse, bit for bit, whatever the thread count.

use super::build::{BinaryBvh, BinaryNode, PrimRef};
use super::node::{ChildWord, WideNode, WIDTH};
use rayon::prelude::*;

/// Binary subtrees with at least this many references are collapsed on their own thread.
const PARALLEL_MIN: u32 = 16 * 1024;

/// Wide nodes in depth-first order and the leaves' items, indexed by their child words.
pub struct Collapsed<T> {
    /// Nodes, the root's first.
    pub nodes: Vec<WideNode>,
    /// Items in leaf order.
    pub items: Vec<T>,
    /// The root's word ([`ChildWord::EMPTY`] for an empty tree).
    pub root: ChildWord,
}

/// Builds the wide tree; `emit_leaf(refs, items)` appends a binary leaf's primitives (1 to 16
/// items) to `items`.
pub fn collapse<T: Send>(
    bin: &BinaryBvh,
    emit_leaf: &(impl Fn(&[PrimRef], &mut Vec<T>) + Sync),
) -> Collapsed<T> {
    collapse_from(bin, emit_leaf, PARALLEL_MIN)
}

/// [`collapse`] forking subtrees of at least `parallel_min` references.
fn collapse_from<T: Send>(
    bin: &BinaryBvh,
    emit_leaf: &(impl Fn(&[PrimRef], &mut Vec<T>) + Sync),
    parallel_min: u32,
) -> Collapsed<T> {
    let mut out = Collapsed::new();
    if !bin.nodes.is_empty() {
        out.root = out.child_word(bin, 0, emit_leaf, parallel_min);
    }
    out
}

impl<T: Send> Collapsed<T> {
    /// An empty tree.
    fn new() -> Self {
        Collapsed {
            nodes: Vec::new(),
            items: Vec::new(),
            root: ChildWord::EMPTY,
        }
    }

    /// Appends the subtree at binary `slot` and returns the word that refers to it.
    fn child_word(
        &mut self,
        bin: &BinaryBvh,
        slot: u32,
        emit_leaf: &(impl Fn(&[PrimRef], &mut Vec<T>) + Sync),
        parallel_min: u32,
    ) -> ChildWord {
        match bin.nodes[slot as usize] {
            BinaryNode::Leaf { first, count, .. } => {
                let start = self.items.len();
                emit_leaf(
                    &bin.refs[first as usize..(first + count) as usize],
                    &mut self.items,
                );
                let added = self.items.len() - start;
                ChildWord::leaf(start as u32, added as u32)
            }
            BinaryNode::Inner { left, right, .. } => {
                let kids = open_children(bin, left, right);
                let index = self.nodes.len();
                self.nodes.push(WideNode::EMPTY);
                let mut node = WideNode::EMPTY;
                if kids
                    .iter()
                    .any(|&k| bin.nodes[k as usize].count() >= parallel_min)
                {
                    let parts: Vec<Collapsed<T>> = kids
                        .par_iter()
                        .map(|&k| {
                            let mut part = Collapsed::new();
                            part.root = part.child_word(bin, k, emit_leaf, parallel_min);
                            part
                        })
                        .collect();
                    for (i, (part, &k)) in parts.into_iter().zip(&kids).enumerate() {
                        let word = self.append(part);
                        node.set(i, &bin.nodes[k as usize].bounds(), word);
                    }
                } else {
                    for (i, &k) in kids.iter().enumerate() {
                        let word = self.child_word(bin, k, emit_leaf, parallel_min);
                        node.set(i, &bin.nodes[k as usize].bounds(), word);
                    }
                }
                self.nodes[index] = node;
                ChildWord::inner(index as u32)
            }
            BinaryNode::Unused => unreachable!("the tree only links used slots"),
        }
    }

    /// Appends a separately collapsed subtree, shifting its node and item indices, and
    /// returns its root's word in this tree.
    fn append(&mut self, part: Collapsed<T>) -> ChildWord {
        let (node_base, item_base) = (self.nodes.len() as u32, self.items.len() as u32);
        let shift = |w: u32| {
            let word = ChildWord(w);
            if word == ChildWord::EMPTY {
                word
            } else if word.is_leaf() {
                let (first, count) = word.leaf_range();
                ChildWord::leaf(first + item_base, count)
            } else {
                ChildWord::inner(word.index() as u32 + node_base)
            }
        };
        self.nodes.extend(part.nodes.into_iter().map(|mut n| {
            n.child = n.child.map(|w| shift(w).0);
            n
        }));
        self.items.extend(part.items);
        shift(part.root.0)
    }
}

/// The binary nodes that become one wide node's children, in order: starting from `left`
/// and `right`, the inner child of largest area is replaced by its two children until there
/// are eight or only leaves remain.
fn open_children(bin: &BinaryBvh, left: u32, right: u32) -> Vec<u32> {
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
    kids
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::wide::BuildConfig;
    use crate::math::{Aabb, Vec3};
    use crate::sampling::Pcg32;

    #[test]
    fn parallel_collapse_is_the_sequential_layout_bit_for_bit() {
        let mut rng = Pcg32::new(3, 7);
        let boxes: Vec<Aabb> = (0..30_000)
            .map(|_| {
                let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 50.0;
                Aabb::from_points(c, c + Vec3::splat(rng.next_f32()))
            })
            .collect();
        let config = BuildConfig {
            max_leaf: 8,
            block: 4,
            traversal_cost: 1.0,
        };
        let bin = BinaryBvh::build(&boxes, config);
        let emit = |refs: &[PrimRef], items: &mut Vec<u32>| {
            items.extend(refs.iter().map(|r| r.id()));
        };
        let words = |c: &Collapsed<u32>| -> Vec<u32> {
            let mut v = vec![c.root.0];
            for n in &c.nodes {
                v.extend(n.child);
                v.extend(n.planes().iter().flatten().map(|f| f.to_bits()));
            }
            v
        };
        let sequential = collapse_from(&bin, &emit, u32::MAX);
        assert!(sequential.nodes.len() > 100);
        for parallel_min in [0, 1, 64, 5000] {
            let parallel = collapse_from(&bin, &emit, parallel_min);
            assert_eq!(
                words(&parallel),
                words(&sequential),
                "fork at {parallel_min}"
            );
            assert_eq!(parallel.items, sequential.items);
        }
        let mut ids = sequential.items.clone();
        ids.sort_unstable();
        assert_eq!(
            ids,
            (0..30_000).collect::<Vec<u32>>(),
            "each primitive once"
        );
    }
}
