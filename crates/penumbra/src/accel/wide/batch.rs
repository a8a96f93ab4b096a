//! Batches of rays through the wide BVH, interleaved to hide memory latency: each ray of
//! a batch takes one step of its walk ([`super::traverse`]) in turn and prefetches what its
//! next step reads, so one ray's wait for memory overlaps the work on the others. Every ray's
//! walk, and so its answer, is exactly the single-ray one; only the order of the work changes.

use super::kernel::NodeKernel;
use super::node::{ChildWord, WideNode};
use super::traverse::{
    any_impl, closest_impl, prefetch, AnyLeaf, AnyStep, AnyWalk, ClosestLeaf, ClosestWalk, Entry,
    Slots,
};
use crate::math::Ray;

/// Rays traversed at once by `closest_batch_impl`: enough that a node requested for one
/// has arrived by the time its turn comes again, few enough that their stacks stay in cache.
pub const IN_FLIGHT: usize = 16;

/// Nearest-first traversal of many rays. With `interleave`, each ray takes one step (a node
/// or a leaf) in turn and prefetches what its next step reads, so the memory latency of one
/// ray's walk overlaps the work on the others; without, the rays go one after another. Each
/// ray's walk, and so its hit, is exactly that of [`closest_impl`]; only the order of the
/// work changes. `start(i)` makes the leaf state
/// of ray `i` and `finish(i, leaf)` receives it when ray `i` is done; `prefetch_leaf` starts
/// loading a leaf's items.
///
/// # Safety
/// The CPU must support `K`'s instruction set.
#[inline(always)]
pub unsafe fn closest_batch_impl<K: NodeKernel, L: ClosestLeaf>(
    nodes: &[WideNode],
    root: ChildWord,
    rays: &[Ray],
    interleave: bool,
    start: &mut impl FnMut(usize) -> L,
    finish: &mut impl FnMut(usize, &L),
    prefetch_leaf: &impl Fn(&L, u32, u32),
) {
    if root == ChildWord::EMPTY || !interleave {
        // One ray after another, in this one function: the per-call set-up of the kernel
        // (saved registers, constants in registers) is paid once per batch, not per ray.
        for (i, ray) in rays.iter().enumerate() {
            let mut leaf = start(i);
            closest_impl::<K>(nodes, root, ray, &mut leaf);
            finish(i, &leaf);
        }
        return;
    }
    let mut slots = batch_slots::<Entry>();
    Lanes::run(
        &mut slots,
        rays.len(),
        |i, s| ClosestWalk::<K>::new(root, &rays[i], s),
        |w, i| w.restart(root, &rays[i]),
        start,
        |w, leaf| w.step(nodes, leaf),
        |i, _, leaf| finish(i, leaf),
        |w, leaf| prefetch_next(nodes, w.word, leaf, prefetch_leaf),
    );
}

/// The rays of a batch, stepped in turn: what [`closest_batch_impl`] and [`any_batch_impl`]
/// share. `step(walk, leaf)` advances one ray and returns false when it is over.
struct Lanes<W, L> {
    lanes: Vec<(W, L, usize)>,
    next: usize,
}

impl<W, L> Lanes<W, L> {
    /// Runs every ray: `new(i, slot)` starts a walk, `restart(walk, i)` reuses one,
    /// `start(i)` makes ray `i`'s leaf state, `step` advances (true: more to do),
    /// `finish(i, walk, leaf)` takes the result, `prefetch(walk, leaf)` loads the next step's
    /// memory.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn run<'s, S>(
        slots: &'s mut [S],
        rays: usize,
        mut new: impl FnMut(usize, &'s mut S) -> W,
        mut restart: impl FnMut(&mut W, usize),
        start: &mut impl FnMut(usize) -> L,
        mut step: impl FnMut(&mut W, &mut L) -> bool,
        mut finish: impl FnMut(usize, &W, &L),
        prefetch: impl Fn(&W, &L),
    ) {
        let mut me = Lanes {
            lanes: Vec::with_capacity(slots.len()),
            next: 0,
        };
        for s in slots.iter_mut().take(rays) {
            let i = me.next;
            me.lanes.push((new(i, s), start(i), i));
            me.next += 1;
        }
        while !me.lanes.is_empty() {
            let mut k = 0;
            while k < me.lanes.len() {
                let (walk, leaf, i) = &mut me.lanes[k];
                if step(walk, leaf) {
                    prefetch(walk, leaf);
                    k += 1;
                    continue;
                }
                finish(*i, walk, leaf);
                if me.next < rays {
                    restart(walk, me.next);
                    *leaf = start(me.next);
                    *i = me.next;
                    me.next += 1;
                    k += 1;
                } else {
                    // Order within the batch does not matter: each ray keeps its index.
                    me.lanes.swap_remove(k);
                }
            }
        }
    }
}

/// Uninitialised stack memory for every ray in flight.
#[inline(always)]
fn batch_slots<T>() -> [Slots<T>; IN_FLIGHT] {
    // SAFETY: as for `slots`: arrays of `MaybeUninit` need no initialisation.
    unsafe { std::mem::MaybeUninit::<[Slots<T>; IN_FLIGHT]>::uninit().assume_init() }
}

/// Starts loading what a walk's next step reads: its node, or its leaf's items.
#[inline(always)]
fn prefetch_next<L>(
    nodes: &[WideNode],
    word: ChildWord,
    leaf: &L,
    prefetch_leaf: &impl Fn(&L, u32, u32),
) {
    if word.is_leaf() {
        let (first, count) = word.leaf_range();
        prefetch_leaf(leaf, first, count);
    } else {
        prefetch(nodes, word.0);
    }
}

/// Any-hit traversal of many rays, interleaved or not as in [`closest_batch_impl`]; `finish(i,
/// blocked, leaf)` receives each ray's answer, the same as [`any_impl`]'s.
///
/// # Safety
/// The CPU must support `K`'s instruction set.
#[inline(always)]
pub unsafe fn any_batch_impl<K: NodeKernel, L: AnyLeaf>(
    nodes: &[WideNode],
    root: ChildWord,
    rays: &[Ray],
    interleave: bool,
    start: &mut impl FnMut(usize) -> L,
    finish: &mut impl FnMut(usize, bool, &L),
    prefetch_leaf: &impl Fn(&L, u32, u32),
) {
    if root == ChildWord::EMPTY || !interleave {
        for (i, ray) in rays.iter().enumerate() {
            let mut leaf = start(i);
            let blocked = any_impl::<K>(nodes, root, ray, &mut leaf);
            finish(i, blocked, &leaf);
        }
        return;
    }
    let mut slots = batch_slots::<u32>();
    Lanes::run(
        &mut slots,
        rays.len(),
        |i, s| AnyWalk::<K>::new(root, &rays[i], s),
        |w, i| w.restart(root, &rays[i]),
        start,
        |w, leaf| w.step(nodes, leaf) == AnyStep::Going,
        |i, w, leaf| finish(i, w.blocked, leaf),
        |w, leaf| prefetch_next(nodes, w.word, leaf, prefetch_leaf),
    );
}
