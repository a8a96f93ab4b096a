//! Coherent packets: up to eight rays with the same direction signs traced together, one
//! ray per AVX2 lane, through the same nodes. A node's children are tested one at a time
//! against all rays of the packet (the per-lane arithmetic of the single-ray kernel, so each
//! ray enters exactly the boxes it would alone); each subtree is visited once for every ray
//! that enters it. For camera rays, which mostly take the same path, this shares the
//! traversal's bookkeeping and branches among eight rays.
//!
//! The rays' answers are those of single-ray traversal, except where two triangles lie within
//! a few ulps of each other along a ray (a shared edge, touching surfaces): the leaves are
//! visited in the packet's order, not each ray's, and the culling of a leaf against the best
//! distance so far allows for the box test's rounding, not the triangle test's, so either
//! triangle may be reported.

use super::kernel::{BoxRay, ROBUST_FAR};
use super::node::{ChildWord, WideNode, WIDTH};
use super::traverse::{prefetch, slots, Stack};
use crate::math::Ray;
use std::arch::x86_64::*;

/// Rays per packet: AVX2 lanes.
pub const PACKET: usize = 8;

/// What packet traversal does at a leaf: test items `first..first + count` against the rays
/// in `active` (bit r: ray r) and lower their `t_max` to any hit.
pub trait PacketLeaf {
    /// Tests a leaf.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    unsafe fn visit(&mut self, first: u32, count: u32, active: u32, t_max: &mut [f32; PACKET]);
}

/// The rays of a packet, lane by lane, as the slab test uses them.
pub struct BoxPacket {
    o: [__m256; 3],
    inv: [__m256; 3],
    inv_far: [__m256; 3],
    t_min: __m256,
    near: [usize; 3],
    far: [usize; 3],
    /// Lanes holding a ray.
    valid: u32,
}

impl BoxPacket {
    /// The packet of `rays` (1 to 8), or `None` when their direction signs differ.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[inline(always)]
    pub unsafe fn new(rays: &[Ray]) -> Option<BoxPacket> {
        debug_assert!((1..=PACKET).contains(&rays.len()));
        let first = BoxRay::new(&rays[0]);
        let (mut o, mut inv, mut inv_far, mut t_min) = (
            [[0.0f32; PACKET]; 3],
            [[1.0f32; PACKET]; 3],
            [[1.0f32; PACKET]; 3],
            [0.0; PACKET],
        );
        for (r, ray) in rays.iter().enumerate() {
            let b = BoxRay::new(ray);
            if b.near() != first.near() {
                return None;
            }
            let (bo, bi, bf, bt) = b.values();
            for a in 0..3 {
                o[a][r] = bo[a];
                inv[a][r] = bi[a];
                inv_far[a][r] = bf[a];
            }
            t_min[r] = bt;
        }
        // Not a closure: one would be compiled apart from the AVX2 caller.
        #[inline(always)]
        unsafe fn v(x: &[f32; PACKET]) -> __m256 {
            _mm256_loadu_ps(x.as_ptr())
        }
        Some(BoxPacket {
            o: [v(&o[0]), v(&o[1]), v(&o[2])],
            inv: [v(&inv[0]), v(&inv[1]), v(&inv[2])],
            inv_far: [v(&inv_far[0]), v(&inv_far[1]), v(&inv_far[2])],
            t_min: v(&t_min),
            near: first.near(),
            far: first.far(),
            valid: (1u32 << rays.len()) - 1,
        })
    }

    /// The rays in `active` that enter child `c` of `n` before their `t_max` (already scaled
    /// by [`ROBUST_FAR`]), and their entry distances: lane for lane the single-ray kernel's
    /// arithmetic.
    ///
    /// # Safety
    /// The CPU must support AVX2, and `c < WIDTH`.
    #[inline(always)]
    unsafe fn child(&self, n: &WideNode, c: usize, t_far: __m256, active: u32) -> (u32, __m256) {
        debug_assert!(c < WIDTH);
        // Intrinsics written out (no closure around them): a closure would be compiled apart
        // from this AVX2 code. SAFETY of the unchecked reads: plane indices come from
        // `BoxRay` (below 6, as `planes` has), and `c < WIDTH` is the caller's promise.
        let p = n.planes();
        let at = |plane: usize| *p.get_unchecked(plane).get_unchecked(c);
        let (o, i, j) = (&self.o, &self.inv, &self.inv_far);
        let nx = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(at(self.near[0])), o[0]), i[0]);
        let ny = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(at(self.near[1])), o[1]), i[1]);
        let nz = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(at(self.near[2])), o[2]), i[2]);
        let fx = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(at(self.far[0])), o[0]), j[0]);
        let fy = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(at(self.far[1])), o[1]), j[1]);
        let fz = _mm256_mul_ps(_mm256_sub_ps(_mm256_set1_ps(at(self.far[2])), o[2]), j[2]);
        let tn = _mm256_max_ps(_mm256_max_ps(nx, ny), _mm256_max_ps(nz, self.t_min));
        let tf = _mm256_min_ps(_mm256_min_ps(fx, fy), _mm256_min_ps(fz, t_far));
        // A NaN far distance enters, as in the single-ray kernels.
        let hit = _mm256_cmp_ps::<_CMP_NGT_UQ>(tn, tf);
        (_mm256_movemask_ps(hit) as u32 & active, tn)
    }
}

/// The smallest lane of `v` among `mask`.
#[inline(always)]
unsafe fn min_lane(v: __m256, mask: u32) -> f32 {
    let mut a = [0.0f32; PACKET];
    _mm256_storeu_ps(a.as_mut_ptr(), v);
    let mut best = f32::INFINITY;
    let mut m = mask;
    while m != 0 {
        let r = m.trailing_zeros() as usize;
        m &= m - 1;
        best = best.min(a[r]);
    }
    best
}

#[derive(Clone, Copy)]
struct PacketEntry {
    word: u32,
    active: u32,
    dist: f32,
}

crate::simd::avx2_fn! {
    /// Nearest-first traversal of a packet: every ray of `p` visits the leaves it enters, nearest
    /// child (by the packet's smallest entry distance) first; `t_max[r]` is lowered by the leaf
    /// test and culls the subtrees ray r can no longer improve on.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    pub unsafe fn closest_packet(
        nodes: &[WideNode],
        root: ChildWord,
        p: &BoxPacket,
        t_max: &mut [f32; PACKET],
        leaf: &mut impl PacketLeaf,
    ) {
        if root == ChildWord::EMPTY {
            return;
        }
        let mut slots = slots();
        let mut stack: Stack<PacketEntry> = Stack::new(&mut slots);
        let (mut word, mut active) = (root, p.valid);
        let robust = _mm256_set1_ps(ROBUST_FAR);
        // The rays' `t_max` scaled by the rounding allowance; changes only at leaves.
        let mut t_far = _mm256_mul_ps(_mm256_loadu_ps(t_max.as_ptr()), robust);
        loop {
            if word.is_leaf() {
                let (first, count) = word.leaf_range();
                leaf.visit(first, count, active, t_max);
                t_far = _mm256_mul_ps(_mm256_loadu_ps(t_max.as_ptr()), robust);
            } else {
                let node = &nodes[word.index()];
                // The children some ray enters, nearest first after the sort below.
                let mut hit = [PacketEntry {
                    word: 0,
                    active: 0,
                    dist: 0.0,
                }; WIDTH];
                let mut n = 0;
                for c in 0..WIDTH {
                    if node.child[c] == ChildWord::EMPTY.0 {
                        continue;
                    }
                    let (mask, tn) = p.child(node, c, t_far, active);
                    if mask != 0 {
                        let e = PacketEntry {
                            word: node.child[c],
                            active: mask,
                            dist: min_lane(tn, mask),
                        };
                        // Insertion by decreasing distance: the nearest ends last.
                        let mut j = n;
                        while j > 0 && hit[j - 1].dist < e.dist {
                            hit[j] = hit[j - 1];
                            j -= 1;
                        }
                        hit[j] = e;
                        n += 1;
                    }
                }
                if n > 0 {
                    for e in &hit[..n - 1] {
                        prefetch(nodes, e.word);
                        stack.push(*e);
                    }
                    word = ChildWord(hit[n - 1].word);
                    active = hit[n - 1].active;
                    continue;
                }
            }
            // The nearest pending subtree that some of its rays can still improve on.
            loop {
                let Some(e) = stack.pop() else { return };
                let live =
                    _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(_mm256_set1_ps(e.dist), t_far))
                        as u32;
                if e.active & live != 0 {
                    word = ChildWord(e.word);
                    active = e.active & live;
                    break;
                }
            }
        }
    }
}
