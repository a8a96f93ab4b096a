//! The 8-wide node and the child-word encoding.

use crate::math::Aabb;

/// Children per node.
pub const WIDTH: usize = 8;

/// One node: the boxes of up to eight children in structure-of-arrays form (one 8-lane load
/// per plane) and their child words. Empty slots have an inverted box that no ray enters.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub struct WideNode {
    /// Per axis (x, y, z): lower planes.
    pub lo: [[f32; WIDTH]; 3],
    /// Per axis: upper planes.
    pub hi: [[f32; WIDTH]; 3],
    /// Child words (see [`ChildWord`]).
    pub child: [u32; WIDTH],
}

const _: () = assert!(std::mem::size_of::<WideNode>() == 224);
// `planes` relies on `hi` following `lo` directly.
const _: () =
    assert!(std::mem::offset_of!(WideNode, hi) == 96 && std::mem::offset_of!(WideNode, lo) == 0);

impl WideNode {
    /// A node with every slot empty.
    pub const EMPTY: WideNode = WideNode {
        lo: [[f32::INFINITY; WIDTH]; 3],
        hi: [[f32::NEG_INFINITY; WIDTH]; 3],
        child: [ChildWord::EMPTY.0; WIDTH],
    };

    /// Sets slot `i`.
    pub fn set(&mut self, i: usize, b: &Aabb, word: ChildWord) {
        for a in 0..3 {
            self.lo[a][i] = b.min[a];
            self.hi[a][i] = b.max[a];
        }
        self.child[i] = word.0;
    }

    /// The six plane arrays: lower x, y, z, then upper x, y, z.
    #[inline(always)]
    pub fn planes(&self) -> &[[f32; WIDTH]; 6] {
        // SAFETY: `lo` and `hi` are adjacent `[[f32; WIDTH]; 3]` fields of a `repr(C)` struct
        // (offsets checked at compile time above), so together they are one `[[f32; WIDTH]; 6]`.
        unsafe { &*(self as *const WideNode as *const [[f32; WIDTH]; 6]) }
    }
}

/// A child reference packed in 32 bits: an inner node index, or a leaf as (first item, count)
/// with bit 31 set, count - 1 in bits 27..31 and the first item in bits 0..27.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChildWord(pub u32);

const LEAF: u32 = 1 << 31;
/// Most items a leaf can hold.
pub const MAX_LEAF_ITEMS: u32 = 16;
/// Most items a structure can hold (first index must fit in 27 bits).
pub const MAX_ITEMS: u32 = 1 << 27;

impl ChildWord {
    /// An empty slot.
    pub const EMPTY: ChildWord = ChildWord(u32::MAX);

    /// An inner node.
    #[inline]
    pub fn inner(index: u32) -> Self {
        debug_assert!(index < LEAF);
        ChildWord(index)
    }

    /// A leaf of `count` (1..=16) items from `first`.
    #[inline]
    pub fn leaf(first: u32, count: u32) -> Self {
        debug_assert!((1..=MAX_LEAF_ITEMS).contains(&count) && first < MAX_ITEMS);
        ChildWord(LEAF | ((count - 1) << 27) | first)
    }

    /// True for leaves (and the empty word, which traversal never reaches).
    #[inline]
    pub fn is_leaf(self) -> bool {
        self.0 & LEAF != 0
    }

    /// Inner node index.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// Leaf (first, count).
    #[inline]
    pub fn leaf_range(self) -> (u32, u32) {
        (self.0 & (MAX_ITEMS - 1), ((self.0 >> 27) & 15) + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn child_words_round_trip() {
        for (first, count) in [(0, 1), (5, 16), (MAX_ITEMS - 1, 7)] {
            let w = ChildWord::leaf(first, count);
            assert!(w.is_leaf());
            assert_eq!(w.leaf_range(), (first, count));
        }
        let w = ChildWord::inner(12345);
        assert!(!w.is_leaf());
        assert_eq!(w.index(), 12345);
    }
}
