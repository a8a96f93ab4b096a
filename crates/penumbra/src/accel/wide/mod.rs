//! The wide BVH: binned-SAH binary build (parallel), collapsed to 8-wide nodes traversed with
//! vectorised box tests.
//!
//! Leaves are ranges of an item array that the owner defines: triangle packets for meshes
//! ([`crate::geometry::MeshBvh`]), primitive ids for the generic form used over scene objects
//! ([`WideBvh::closest`], with the same interface as the other accelerators).

mod batch;
pub mod build;
mod collapse;
mod kernel;
pub mod node;
#[cfg(target_arch = "x86_64")]
pub(crate) mod packet;
pub mod presplit;
mod traverse;

pub use batch::IN_FLIGHT;
#[cfg(target_arch = "x86_64")]
pub(crate) use kernel::ROBUST_FAR;
pub use traverse::{AnyLeaf, ClosestLeaf};

use crate::math::{Aabb, Ray};
pub use build::{BinaryBvh, BuildConfig, PrimRef};
pub use node::{ChildWord, WideNode};
pub use presplit::presplit;

/// The kernel used where AVX2 is absent: SSE2 on x86-64, scalar elsewhere.
#[cfg(target_arch = "x86_64")]
type Baseline = kernel::Sse;
#[cfg(not(target_arch = "x86_64"))]
type Baseline = kernel::Portable;

/// An 8-wide BVH over items that the owner stores.
#[derive(Clone, Debug, Default)]
pub struct WideBvh {
    /// Nodes in depth-first order.
    pub nodes: Vec<WideNode>,
    root: Option<ChildWord>,
    bounds: Aabb,
    /// For the generic form: primitive ids in leaf order.
    items: Vec<u32>,
}

/// Leaf settings of the generic form: single primitives tested one by one.
const GENERIC: BuildConfig = BuildConfig {
    max_leaf: 4,
    block: 1,
    traversal_cost: 0.5,
};

impl WideBvh {
    /// Builds the tree and its leaves' items: `emit_leaf(refs, items)` appends a binary
    /// leaf's primitives (1 to 16 items) to `items`, which the owner keeps beside the tree.
    /// It runs on several threads, each with its own `items`, joined in leaf order.
    pub fn build_with<T: Send>(
        bounds: &[Aabb],
        config: BuildConfig,
        emit_leaf: &(impl Fn(&[PrimRef], &mut Vec<T>) + Sync),
    ) -> (WideBvh, Vec<T>) {
        Self::from_binary(BinaryBvh::build(bounds, config), emit_leaf)
    }

    /// As [`WideBvh::build_with`], over prepared references (e.g. from [`presplit()`]).
    pub fn build_with_refs<T: Send>(
        refs: Vec<PrimRef>,
        config: BuildConfig,
        emit_leaf: &(impl Fn(&[PrimRef], &mut Vec<T>) + Sync),
    ) -> (WideBvh, Vec<T>) {
        Self::from_binary(BinaryBvh::build_refs(refs, config), emit_leaf)
    }

    fn from_binary<T: Send>(
        bin: BinaryBvh,
        emit_leaf: &(impl Fn(&[PrimRef], &mut Vec<T>) + Sync),
    ) -> (WideBvh, Vec<T>) {
        let total = bin.nodes.first().map_or(Aabb::EMPTY, |n| n.bounds());
        let collapse::Collapsed {
            mut nodes,
            items,
            root,
        } = collapse::collapse(&bin, emit_leaf);
        // Leaf words hold the first item in 27 bits; past that they would alias silently.
        assert!(
            items.len() <= node::MAX_ITEMS as usize,
            "a BVH of {} leaf items exceeds the {} that child words address",
            items.len(),
            node::MAX_ITEMS
        );
        nodes.shrink_to_fit();
        let bvh = WideBvh {
            nodes: crate::huge_pages::advise_huge_pages(nodes),
            root: (root != ChildWord::EMPTY).then_some(root),
            bounds: total,
            items: Vec::new(),
        };
        (bvh, items)
    }

    /// The generic form over primitives with these bounds (see [`WideBvh::closest`]).
    pub fn build(bounds: &[Aabb]) -> WideBvh {
        let (mut bvh, mut items) = WideBvh::build_with(bounds, GENERIC, &|refs, items| {
            items.extend(refs.iter().map(|r| r.id()));
        });
        items.shrink_to_fit();
        bvh.items = items;
        bvh
    }

    /// The root's child word ([`ChildWord::EMPTY`] for an empty tree).
    pub fn root_word(&self) -> ChildWord {
        self.root.unwrap_or(ChildWord::EMPTY)
    }

    /// Bounds of everything in the tree.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Heap bytes held by nodes and the generic item array.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<WideNode>() + self.items.capacity() * 4
    }

    /// Nearest-first traversal over leaves: `leaf(first, count, t_max)` tests items
    /// `first..first + count` and lowers `t_max` on a hit.
    #[inline]
    pub fn closest_leaves(&self, ray: &Ray, leaf: &mut impl ClosestLeaf) {
        let Some(root) = self.root else { return };
        crate::simd::dispatch!(
            call avx2 => closest_avx2,
            baseline => traverse::closest_impl::<Baseline>;
            (&self.nodes, root, ray, leaf)
        )
    }

    /// [`WideBvh::closest_leaves`] for many rays at once, with `interleave` interleaved to
    /// hide memory latency (each ray's result is the same as alone): `start(i)` makes ray `i`'s leaf state,
    /// `finish(i, leaf)` receives it when the ray is done, `prefetch_leaf(leaf, first, count)`
    /// starts loading a leaf's items.
    #[inline]
    pub fn closest_leaves_batch<L: ClosestLeaf>(
        &self,
        rays: &[Ray],
        interleave: bool,
        start: &mut impl FnMut(usize) -> L,
        finish: &mut impl FnMut(usize, &L),
        prefetch_leaf: &impl Fn(&L, u32, u32),
    ) {
        let (nodes, root) = (&self.nodes, self.root_word());
        // SAFETY (both arms): each kernel runs at a level that has its instructions.
        crate::simd::dispatch!(
            avx2 => unsafe {
                batch::closest_batch_impl::<kernel::Avx2, L>(nodes, root, rays, interleave, start, finish, prefetch_leaf)
            },
            baseline => unsafe {
                batch::closest_batch_impl::<Baseline, L>(nodes, root, rays, interleave, start, finish, prefetch_leaf)
            },
        )
    }

    /// Any-hit traversal over leaves: stops when `leaf(first, count, t_max)` returns true.
    #[inline]
    pub fn any_leaves(&self, ray: &Ray, leaf: &mut impl AnyLeaf) -> bool {
        let Some(root) = self.root else { return false };
        crate::simd::dispatch!(
            call avx2 => any_avx2,
            baseline => traverse::any_impl::<Baseline>;
            (&self.nodes, root, ray, leaf)
        )
    }

    /// [`WideBvh::any_leaves`] for many rays at once, interleaved or not as in
    /// [`WideBvh::closest_leaves_batch`]: `finish(i, blocked, leaf)` receives ray `i`'s answer.
    #[inline]
    pub fn any_leaves_batch<L: AnyLeaf>(
        &self,
        rays: &[Ray],
        interleave: bool,
        start: &mut impl FnMut(usize) -> L,
        finish: &mut impl FnMut(usize, bool, &L),
        prefetch_leaf: &impl Fn(&L, u32, u32),
    ) {
        let (nodes, root) = (&self.nodes, self.root_word());
        // SAFETY (both arms): each kernel runs at a level that has its instructions.
        crate::simd::dispatch!(
            avx2 => unsafe {
                batch::any_batch_impl::<kernel::Avx2, L>(nodes, root, rays, interleave, start, finish, prefetch_leaf)
            },
            baseline => unsafe {
                batch::any_batch_impl::<Baseline, L>(nodes, root, rays, interleave, start, finish, prefetch_leaf)
            },
        )
    }

    /// Generic form: nearest hit, where `test(prim, t_max)` intersects one primitive.
    #[inline]
    pub fn closest<H: Copy>(
        &self,
        ray: &Ray,
        mut test: impl FnMut(u32, f32) -> Option<(f32, H)>,
    ) -> Option<(u32, f32, H)> {
        let mut best = None;
        self.closest_leaves(ray, &mut |first: u32, count: u32, t_max: &mut f32| {
            for &p in &self.items[first as usize..(first + count) as usize] {
                if let Some((t, h)) = test(p, *t_max) {
                    if t < *t_max {
                        *t_max = t;
                        best = Some((p, t, h));
                    }
                }
            }
        });
        best
    }

    /// Generic form: true when `test(prim, t_max)` reports any hit.
    #[inline]
    pub fn any(&self, ray: &Ray, mut test: impl FnMut(u32, f32) -> bool) -> bool {
        self.any_leaves(ray, &mut |first: u32, count: u32, t_max: f32| {
            self.items[first as usize..(first + count) as usize]
                .iter()
                .any(|&p| test(p, t_max))
        })
    }
}

crate::simd::avx2_fn! {
    /// The nearest-first walk with the AVX2 node kernel.
    ///
    /// # Safety
    /// The CPU must support the AVX2 level.
    unsafe fn closest_avx2(
        nodes: &[WideNode],
        root: ChildWord,
        ray: &Ray,
        leaf: &mut impl ClosestLeaf,
    ) {
        traverse::closest_impl::<kernel::Avx2>(nodes, root, ray, leaf)
    }

    /// The any-hit walk with the AVX2 node kernel.
    ///
    /// # Safety
    /// The CPU must support the AVX2 level.
    unsafe fn any_avx2(
        nodes: &[WideNode],
        root: ChildWord,
        ray: &Ray,
        leaf: &mut impl AnyLeaf,
    ) -> bool {
        traverse::any_impl::<kernel::Avx2>(nodes, root, ray, leaf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::BruteForce;
    use crate::math::Vec3;
    use crate::sampling::Pcg32;

    #[test]
    fn generic_form_matches_brute_force_on_boxes() {
        let mut rng = Pcg32::new(5, 9);
        for n in [1usize, 3, 9, 70, 3000] {
            let boxes: Vec<Aabb> = (0..n)
                .map(|_| {
                    let c = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
                    let e = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 0.4;
                    Aabb::from_points(c - e, c + e)
                })
                .collect();
            let wide = WideBvh::build(&boxes);
            let brute = BruteForce::build(&boxes);
            for k in 0..3000 {
                let o = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 12.0 - 1.0;
                let mut d = Vec3::new(
                    rng.next_f32() - 0.5,
                    rng.next_f32() - 0.5,
                    rng.next_f32() - 0.5,
                );
                if k % 7 == 0 {
                    d.y = 0.0; // axis-parallel rays
                }
                let ray = Ray {
                    t_max: if k % 5 == 0 { 3.0 } else { f32::INFINITY },
                    ..Ray::new(o, d)
                };
                let inv = d.recip();
                let test = |p: u32, tmax: f32| {
                    boxes[p as usize]
                        .intersect(&Ray { t_max: tmax, ..ray }, inv)
                        .map(|(t0, _)| (t0, ()))
                };
                let got = wide.closest(&ray, test).map(|h| h.1);
                let want = brute.closest(&ray, test).map(|h| h.1);
                assert_eq!(got, want, "n={n} ray {k}");
                assert_eq!(
                    wide.any(&ray, |p, tm| test(p, tm).is_some()),
                    want.is_some()
                );
            }
        }
    }

    crate::accel::conformance::suite!(WideBvh, pathological_bytes = 256);

    #[test]
    fn empty_tree_finds_nothing() {
        let w = WideBvh::build(&[]);
        assert!(w
            .closest(&Ray::new(Vec3::ZERO, Vec3::X), |_, _| Some((1.0, ())))
            .is_none());
        assert!(!w.any(&Ray::new(Vec3::ZERO, Vec3::X), |_, _| true));
    }
}
