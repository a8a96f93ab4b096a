//! Traversal of the wide BVH: eight slab tests at once, children visited nearest first
//! (closest hit) or in any order (any hit).
//!
//! Each walk advances one node or leaf per step, so that [`super::batch`] can interleave
//! several. Generic over the node kernel ([`super::kernel`]): the caller instantiates it inside a
//! function compiled for that kernel's instruction set.

use super::kernel::{BoxRay, NodeKernel, ROBUST_FAR};
use super::node::{ChildWord, WideNode, WIDTH};
use crate::math::Ray;

/// What the closest-hit traversal does at a leaf: test items `first..first + count` and lower
/// `t_max` to any hit. Closures implement it; the triangle-packet leaf implements it as a type
/// whose `visit` is forced inline, which a closure cannot be.
pub trait ClosestLeaf {
    /// Tests a leaf.
    fn visit(&mut self, first: u32, count: u32, t_max: &mut f32);
}

impl<F: FnMut(u32, u32, &mut f32)> ClosestLeaf for F {
    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, t_max: &mut f32) {
        self(first, count, t_max)
    }
}

/// What the any-hit traversal does at a leaf: true to stop (something blocks the ray).
pub trait AnyLeaf {
    /// Tests a leaf.
    fn visit(&mut self, first: u32, count: u32, t_max: f32) -> bool;
}

impl<F: FnMut(u32, u32, f32) -> bool> AnyLeaf for F {
    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, t_max: f32) -> bool {
        self(first, count, t_max)
    }
}

/// Stack depth: at most 7 entries per level and the binary tree is at most
/// `SAH_DEPTH + 32` deep, so this never overflows.
const STACK: usize = (super::build::SAH_DEPTH + 33) * (WIDTH - 1);

#[derive(Clone, Copy)]
pub(super) struct Entry {
    word: u32,
    dist: f32,
}

/// Stack memory: not zeroed on creation, since clearing kilobytes per ray would cost more
/// than a typical traversal. Only slots below the stack's `len` are ever read.
pub(super) type Slots<T> = [std::mem::MaybeUninit<T>; STACK];

/// Uninitialised slots for a [`Stack`].
#[inline(always)]
pub(super) fn slots<T>() -> Slots<T> {
    // SAFETY: an array of `MaybeUninit` needs no initialisation (the pattern documented for
    // `MaybeUninit` arrays); an array-repeat expression would be zeroed by memset.
    unsafe { std::mem::MaybeUninit::<Slots<T>>::uninit().assume_init() }
}

/// A fixed-capacity stack over borrowed [`Slots`]. The slots live in their own local so that
/// `len` is not part of a dynamically indexed array's memory: LLVM then keeps it in a
/// register instead of storing and reloading it at every push and pop.
pub(super) struct Stack<'a, T: Copy> {
    slots: &'a mut Slots<T>,
    len: usize,
}

impl<'a, T: Copy> Stack<'a, T> {
    #[inline(always)]
    pub(super) fn new(slots: &'a mut Slots<T>) -> Self {
        Stack { slots, len: 0 }
    }

    #[inline(always)]
    pub(super) fn push(&mut self, v: T) {
        self.slots[self.len].write(v);
        self.len += 1;
    }

    #[inline(always)]
    pub(super) fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: every slot below the old `len` was written by `push` or `set`.
        Some(unsafe { self.slots[self.len].assume_init() })
    }

    /// Slot `i`, which must be below `len` (checked in debug builds: the only caller, the
    /// insertion sort of a pushed run, keeps its indices below `len` by construction).
    #[inline(always)]
    fn get(&self, i: usize) -> T {
        debug_assert!(i < self.len);
        // SAFETY: `i < len <= STACK` (see above), and slots below `len` are initialised.
        unsafe { self.slots.get_unchecked(i).assume_init() }
    }

    /// Overwrites slot `i`, which must be below `len` (as for [`Stack::get`]).
    #[inline(always)]
    fn set(&mut self, i: usize, v: T) {
        debug_assert!(i < self.len);
        // SAFETY: `i < len <= STACK`.
        unsafe { self.slots.get_unchecked_mut(i).write(v) };
    }
}

/// Starts loading an inner child's node: with several children to visit, the memory
/// latency of the later ones overlaps the work on the first.
#[inline(always)]
#[cfg_attr(not(target_arch = "x86_64"), allow(unused_variables))]
pub(super) fn prefetch(nodes: &[WideNode], word: u32) {
    #[cfg(target_arch = "x86_64")]
    if !ChildWord(word).is_leaf() {
        if let Some(n) = nodes.get(word as usize) {
            let p = n as *const WideNode as *const i8;
            // SAFETY: prefetching has no architectural effect; the address is of a live node.
            unsafe {
                use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
                _mm_prefetch::<_MM_HINT_T0>(p);
                _mm_prefetch::<_MM_HINT_T0>(p.add(64));
                _mm_prefetch::<_MM_HINT_T0>(p.add(128));
                _mm_prefetch::<_MM_HINT_T0>(p.add(192));
            }
        }
    }
}

/// One ray's nearest-first traversal, advanced one node or leaf at a time by
/// [`ClosestWalk::step`]: the single-ray loop steps it to the end, the batch interleaves
/// several (see [`closest_batch_impl`]).
pub(super) struct ClosestWalk<'a, K: NodeKernel> {
    r: K::Prepared,
    t_max: f32,
    /// The node or leaf to process next.
    pub(super) word: ChildWord,
    stack: Stack<'a, Entry>,
}

impl<'a, K: NodeKernel> ClosestWalk<'a, K> {
    /// A walk of `ray` from `root` (not empty).
    ///
    /// # Safety
    /// The CPU must support `K`'s instruction set.
    #[inline(always)]
    pub(super) unsafe fn new(root: ChildWord, ray: &Ray, slots: &'a mut Slots<Entry>) -> Self {
        ClosestWalk {
            r: K::prepare(&BoxRay::new(ray)),
            t_max: ray.t_max,
            word: root,
            stack: Stack::new(slots),
        }
    }

    /// Starts over with another ray, keeping the stack memory.
    ///
    /// # Safety
    /// As for [`ClosestWalk::new`].
    #[inline(always)]
    pub(super) unsafe fn restart(&mut self, root: ChildWord, ray: &Ray) {
        self.r = K::prepare(&BoxRay::new(ray));
        self.t_max = ray.t_max;
        self.word = root;
        self.stack.len = 0;
    }

    /// Processes the current node or leaf and picks the next; false when the walk is over.
    /// `leaf(first, count, t_max)` tests a leaf's items and lowers `t_max` to any hit it
    /// finds; nodes entered beyond the current `t_max` are skipped.
    ///
    /// # Safety
    /// The CPU must support `K`'s instruction set.
    #[inline(always)]
    pub(super) unsafe fn step(&mut self, nodes: &[WideNode], leaf: &mut impl ClosestLeaf) -> bool {
        let stack = &mut self.stack;
        if self.word.is_leaf() {
            let (first, count) = self.word.leaf_range();
            leaf.visit(first, count, &mut self.t_max);
        } else {
            let node = &nodes[self.word.index()];
            let (mut mask, dist) = K::intersect(node, &self.r, self.t_max);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    self.word = ChildWord(node.child[first]);
                    return true;
                }
                let second = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    // Two (the most common case after one): visit the nearer, push the other.
                    // On a tie the second goes first, as the sort below would order them.
                    let (near, far) = if dist[first] < dist[second] {
                        (first, second)
                    } else {
                        (second, first)
                    };
                    prefetch(nodes, node.child[far]);
                    stack.push(Entry {
                        word: node.child[far],
                        dist: dist[far],
                    });
                    self.word = ChildWord(node.child[near]);
                    return true;
                }
                mask |= 1 << second;
                // Push every hit child, keeping the pushed run sorted by decreasing distance
                // (insertion sort: at most eight), so the nearest ends on top.
                let base = stack.len;
                prefetch(nodes, node.child[first]);
                stack.push(Entry {
                    word: node.child[first],
                    dist: dist[first],
                });
                while mask != 0 {
                    let i = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let e = Entry {
                        word: node.child[i],
                        dist: dist[i],
                    };
                    prefetch(nodes, e.word);
                    stack.push(e);
                    let mut j = stack.len - 1;
                    while j > base && stack.get(j - 1).dist < e.dist {
                        stack.set(j, stack.get(j - 1));
                        j -= 1;
                    }
                    stack.set(j, e);
                }
                self.word = ChildWord(stack.pop().expect("just pushed").word);
                return true;
            }
        }
        // Pop the nearest pending node that can still hold a closer hit.
        loop {
            let Some(e) = stack.pop() else { return false };
            // With the same rounding allowance as the slab test: a box entered at the current
            // best distance may still hold a hit a few ulps nearer.
            if e.dist <= self.t_max * ROBUST_FAR {
                self.word = ChildWord(e.word);
                return true;
            }
        }
    }
}

/// Nearest-first traversal. `leaf(first, count, t_max)` tests a leaf's items and lowers
/// `t_max` to any hit it finds; nodes entered beyond the current `t_max` are skipped.
///
/// # Safety
/// The CPU must support `K`'s instruction set.
#[inline(always)]
pub unsafe fn closest_impl<K: NodeKernel>(
    nodes: &[WideNode],
    root: ChildWord,
    ray: &Ray,
    leaf: &mut impl ClosestLeaf,
) {
    if root == ChildWord::EMPTY {
        return;
    }
    let mut slots = slots();
    let mut walk = ClosestWalk::<K>::new(root, ray, &mut slots);
    while walk.step(nodes, leaf) {}
}

/// One ray's any-hit traversal (no ordering), advanced one node or leaf at a time by
/// [`AnyWalk::step`], as [`ClosestWalk`] is for the nearest hit.
pub(super) struct AnyWalk<'a, K: NodeKernel> {
    r: K::Prepared,
    t_max: f32,
    pub(super) word: ChildWord,
    stack: Stack<'a, u32>,
    /// Set when a step found something blocking the ray.
    pub(super) blocked: bool,
}

/// What one step of an [`AnyWalk`] found.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum AnyStep {
    /// More to visit: the walk's `word` is next.
    Going,
    /// Something blocks the ray.
    Blocked,
    /// Nothing does.
    Clear,
}

impl<'a, K: NodeKernel> AnyWalk<'a, K> {
    /// A walk of `ray` from `root` (not empty).
    ///
    /// # Safety
    /// The CPU must support `K`'s instruction set.
    #[inline(always)]
    pub(super) unsafe fn new(root: ChildWord, ray: &Ray, slots: &'a mut Slots<u32>) -> Self {
        AnyWalk {
            r: K::prepare(&BoxRay::new(ray)),
            t_max: ray.t_max,
            word: root,
            stack: Stack::new(slots),
            blocked: false,
        }
    }

    /// Starts over with another ray, keeping the stack memory.
    ///
    /// # Safety
    /// As for [`AnyWalk::new`].
    #[inline(always)]
    pub(super) unsafe fn restart(&mut self, root: ChildWord, ray: &Ray) {
        self.r = K::prepare(&BoxRay::new(ray));
        self.t_max = ray.t_max;
        self.word = root;
        self.stack.len = 0;
        self.blocked = false;
    }

    /// Processes the current node or leaf; `leaf(first, count, t_max)` is true when
    /// something in the leaf blocks the ray.
    ///
    /// # Safety
    /// The CPU must support `K`'s instruction set.
    #[inline(always)]
    pub(super) unsafe fn step(&mut self, nodes: &[WideNode], leaf: &mut impl AnyLeaf) -> AnyStep {
        if self.word.is_leaf() {
            let (first, count) = self.word.leaf_range();
            if leaf.visit(first, count, self.t_max) {
                self.blocked = true;
                return AnyStep::Blocked;
            }
        } else {
            let node = &nodes[self.word.index()];
            let (mut mask, _) = K::intersect(node, &self.r, self.t_max);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                while mask != 0 {
                    let i = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    self.stack.push(node.child[i]);
                }
                self.word = ChildWord(node.child[first]);
                return AnyStep::Going;
            }
        }
        match self.stack.pop() {
            Some(w) => {
                self.word = ChildWord(w);
                AnyStep::Going
            }
            None => AnyStep::Clear,
        }
    }
}

/// Any-hit traversal: no ordering, stops as soon as `leaf(first, count, t_max)` says so.
///
/// # Safety
/// The CPU must support `K`'s instruction set.
#[inline(always)]
pub unsafe fn any_impl<K: NodeKernel>(
    nodes: &[WideNode],
    root: ChildWord,
    ray: &Ray,
    leaf: &mut impl AnyLeaf,
) -> bool {
    if root == ChildWord::EMPTY {
        return false;
    }
    let mut slots = slots();
    let mut walk = AnyWalk::<K>::new(root, ray, &mut slots);
    loop {
        match walk.step(nodes, leaf) {
            AnyStep::Going => {}
            AnyStep::Blocked => return true,
            AnyStep::Clear => return false,
        }
    }
}
