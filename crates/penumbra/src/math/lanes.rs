//! Sixteen lanes of `f32` and of 3-vectors, for code that runs one computation over sixteen
//! paths at once (the path tracer's vertex, `integrator/path_lanes.rs`).
//!
//! Plain arrays whose operations are loops over the lanes: inlined into a function compiled
//! for AVX-512 each loop is one 16-wide instruction, for AVX2 two, for SSE2 four. Each lane
//! does exactly the IEEE operation that the scalar code (glam's `Vec3`, `f32`) does, in the
//! same order, so a lane's result is bit for bit the scalar one (Rust never contracts `a * b +
//! c` into a fused multiply-add, and `sqrt` and division are correctly rounded everywhere).

use super::Vec3;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Number of lanes.
pub const F32S_LANES: usize = 16;

/// Sixteen `f32`s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub struct F32s(pub [f32; F32S_LANES]);

/// Sixteen booleans: the result of a lane-wise comparison.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Mask(pub [bool; F32S_LANES]);

/// Sixteen 3-vectors, one array per component.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3s {
    /// x of each lane.
    pub x: F32s,
    /// y of each lane.
    pub y: F32s,
    /// z of each lane.
    pub z: F32s,
}

const _: () = assert!(std::mem::size_of::<F32s>() == 64);

/// `out[i] = f(i)` for each lane.
#[inline(always)]
fn lanes<T: Copy + Default>(f: impl Fn(usize) -> T) -> [T; F32S_LANES] {
    let mut out = [T::default(); F32S_LANES];
    for (i, o) in out.iter_mut().enumerate() {
        *o = f(i);
    }
    out
}

impl F32s {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: f32) -> Self {
        F32s([x; F32S_LANES])
    }

    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> f32) -> Self {
        F32s(lanes(f))
    }

    /// Lane `k` is `values[index[k]]`; every index must be below `values.len()` (checked
    /// once for all lanes, so that the loads can be one gather).
    #[inline(always)]
    pub fn gather(values: &[f32], index: &[u32; F32S_LANES]) -> Self {
        assert!(index.iter().all(|&i| (i as usize) < values.len()));
        let mut out = F32s::splat(0.0);
        for (o, &i) in out.0.iter_mut().zip(index) {
            // SAFETY: every index was checked just above.
            *o = unsafe { *values.get_unchecked(i as usize) };
        }
        out
    }

    /// `f` of each lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f32) -> f32) -> Self {
        F32s(lanes(|i| f(self.0[i])))
    }

    /// `f` of each pair of lanes.
    #[inline(always)]
    pub fn zip(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        F32s(lanes(|i| f(self.0[i], o.0[i])))
    }

    /// `f` of each pair of lanes, as a mask.
    #[inline(always)]
    fn test(self, o: Self, f: impl Fn(f32, f32) -> bool) -> Mask {
        Mask(lanes(|i| f(self.0[i], o.0[i])))
    }

    /// Square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f32::sqrt)
    }

    /// `f32::max` of each lane.
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        self.zip(o, f32::max)
    }

    /// `f32::min` of each lane.
    #[inline(always)]
    pub fn min(self, o: Self) -> Self {
        self.zip(o, f32::min)
    }

    /// `self < o` per lane.
    #[inline(always)]
    pub fn lt(self, o: Self) -> Mask {
        self.test(o, |a, b| a < b)
    }

    /// `self <= o` per lane.
    #[inline(always)]
    pub fn le(self, o: Self) -> Mask {
        self.test(o, |a, b| a <= b)
    }

    /// `self > o` per lane.
    #[inline(always)]
    pub fn gt(self, o: Self) -> Mask {
        self.test(o, |a, b| a > b)
    }

    /// `self >= o` per lane.
    #[inline(always)]
    pub fn ge(self, o: Self) -> Mask {
        self.test(o, |a, b| a >= b)
    }

    /// `self == o` per lane.
    #[inline(always)]
    pub fn eq(self, o: Self) -> Mask {
        self.test(o, |a, b| a == b)
    }

    /// Finite per lane.
    #[inline(always)]
    pub fn is_finite(self) -> Mask {
        Mask(lanes(|i| self.0[i].is_finite()))
    }
}

impl Mask {
    /// Every lane `b`.
    #[inline(always)]
    pub fn splat(b: bool) -> Self {
        Mask([b; F32S_LANES])
    }

    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> bool) -> Self {
        Mask(lanes(f))
    }

    /// Per lane: `a` where set, else `b`.
    #[inline(always)]
    pub fn select(self, a: F32s, b: F32s) -> F32s {
        F32s(lanes(|i| if self.0[i] { a.0[i] } else { b.0[i] }))
    }

    /// Per lane: `a` where set, else `b`.
    #[inline(always)]
    pub fn select3(self, a: Vec3s, b: Vec3s) -> Vec3s {
        Vec3s {
            x: self.select(a.x, b.x),
            y: self.select(a.y, b.y),
            z: self.select(a.z, b.z),
        }
    }
}

macro_rules! lane_op {
    ($trait:ident, $f:ident, $op:tt) => {
        impl $trait for F32s {
            type Output = F32s;
            #[inline(always)]
            fn $f(self, o: F32s) -> F32s {
                self.zip(o, |a, b| a $op b)
            }
        }
        impl $trait<f32> for F32s {
            type Output = F32s;
            #[inline(always)]
            fn $f(self, o: f32) -> F32s {
                self.map(|a| a $op o)
            }
        }
        impl $trait<F32s> for f32 {
            type Output = F32s;
            #[inline(always)]
            fn $f(self, o: F32s) -> F32s {
                o.map(|b| self $op b)
            }
        }
        impl $trait for Vec3s {
            type Output = Vec3s;
            #[inline(always)]
            fn $f(self, o: Vec3s) -> Vec3s {
                Vec3s { x: self.x $op o.x, y: self.y $op o.y, z: self.z $op o.z }
            }
        }
        impl $trait<F32s> for Vec3s {
            type Output = Vec3s;
            #[inline(always)]
            fn $f(self, o: F32s) -> Vec3s {
                Vec3s { x: self.x $op o, y: self.y $op o, z: self.z $op o }
            }
        }
        impl $trait<f32> for Vec3s {
            type Output = Vec3s;
            #[inline(always)]
            fn $f(self, o: f32) -> Vec3s {
                Vec3s { x: self.x $op o, y: self.y $op o, z: self.z $op o }
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for F32s {
    type Output = F32s;
    #[inline(always)]
    fn neg(self) -> F32s {
        self.map(|a| -a)
    }
}

impl Neg for Vec3s {
    type Output = Vec3s;
    #[inline(always)]
    fn neg(self) -> Vec3s {
        Vec3s {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

impl BitAnd for Mask {
    type Output = Mask;
    #[inline(always)]
    fn bitand(self, o: Mask) -> Mask {
        Mask(lanes(|i| self.0[i] & o.0[i]))
    }
}

impl BitOr for Mask {
    type Output = Mask;
    #[inline(always)]
    fn bitor(self, o: Mask) -> Mask {
        Mask(lanes(|i| self.0[i] | o.0[i]))
    }
}

impl Not for Mask {
    type Output = Mask;
    #[inline(always)]
    fn not(self) -> Mask {
        Mask(lanes(|i| !self.0[i]))
    }
}

impl Vec3s {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: Vec3) -> Self {
        Vec3s {
            x: F32s::splat(v.x),
            y: F32s::splat(v.y),
            z: F32s::splat(v.z),
        }
    }

    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> Vec3) -> Self {
        let mut v = Vec3s::splat(Vec3::ZERO);
        for i in 0..F32S_LANES {
            let a = f(i);
            v.x.0[i] = a.x;
            v.y.0[i] = a.y;
            v.z.0[i] = a.z;
        }
        v
    }

    /// [`F32s::gather`] of each axis's values.
    #[inline(always)]
    pub fn gather(values: &[Vec<f32>; 3], index: &[u32; F32S_LANES]) -> Self {
        Vec3s {
            x: F32s::gather(&values[0], index),
            y: F32s::gather(&values[1], index),
            z: F32s::gather(&values[2], index),
        }
    }

    /// Sets lane `i` to `v`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, v: Vec3) {
        self.x.0[i] = v.x;
        self.y.0[i] = v.y;
        self.z.0[i] = v.z;
    }

    /// Lane `i`.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Vec3 {
        Vec3::new(self.x.0[i], self.y.0[i], self.z.0[i])
    }

    /// Dot product per lane, summed as glam's `Vec3::dot`: `(x x' + y y') + z z'`.
    #[inline(always)]
    pub fn dot(self, o: Vec3s) -> F32s {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Cross product per lane, as glam's `Vec3::cross`.
    #[inline(always)]
    pub fn cross(self, o: Vec3s) -> Vec3s {
        Vec3s {
            x: self.y * o.z - o.y * self.z,
            y: self.z * o.x - o.z * self.x,
            z: self.x * o.y - o.x * self.y,
        }
    }

    /// Unit length per lane, as glam's `Vec3::normalize`: times `1 / sqrt(dot)`.
    #[inline(always)]
    pub fn normalize(self) -> Vec3s {
        self * (1.0 / self.dot(self).sqrt())
    }

    /// The largest component per lane, as glam's `Vec3::max_element`.
    #[inline(always)]
    pub fn max_element(self) -> F32s {
        let max = |a: F32s, b: F32s| a.gt(b).select(a, b);
        max(self.x, max(self.y, self.z))
    }

    /// Absolute value of each component.
    #[inline(always)]
    pub fn abs(self) -> Vec3s {
        Vec3s {
            x: self.x.map(f32::abs),
            y: self.y.map(f32::abs),
            z: self.z.map(f32::abs),
        }
    }

    /// All three components zero, per lane.
    #[inline(always)]
    pub fn is_zero(self) -> Mask {
        let zero = F32s::splat(0.0);
        self.x.eq(zero) & self.y.eq(zero) & self.z.eq(zero)
    }

    /// All three components finite, per lane.
    #[inline(always)]
    pub fn is_finite(self) -> Mask {
        self.x.is_finite() & self.y.is_finite() & self.z.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gathers_read_each_lanes_entry() {
        let values: Vec<f32> = (0..40).map(|i| i as f32 * 1.5).collect();
        let index: [u32; F32S_LANES] = std::array::from_fn(|k| (k * 7 % 40) as u32);
        let g = F32s::gather(&values, &index);
        let axes = [
            values.clone(),
            values.iter().map(|v| -v).collect(),
            values.clone(),
        ];
        let g3 = Vec3s::gather(&axes, &index);
        for k in 0..F32S_LANES {
            assert_eq!(g.0[k], values[index[k] as usize]);
            assert_eq!(g3.y.0[k], -values[index[k] as usize]);
        }
    }

    fn vectors() -> Vec3s {
        Vec3s::from_fn(|i| {
            let f = i as f32;
            Vec3::new(0.3 * f - 2.0, 1.7 - 0.11 * f * f, (f * 0.9).sin() * 3.0)
        })
    }

    #[test]
    fn vector_lanes_equal_glam_bit_for_bit() {
        let (a, b) = (
            vectors(),
            vectors() * F32s::splat(0.37) + Vec3s::splat(Vec3::X),
        );
        for i in 0..F32S_LANES {
            let (va, vb) = (a.lane(i), b.lane(i));
            assert_eq!(a.dot(b).0[i].to_bits(), va.dot(vb).to_bits());
            assert_eq!(a.cross(b).lane(i), va.cross(vb));
            assert_eq!(a.normalize().lane(i), va.normalize());
            assert_eq!(a.max_element().0[i], va.max_element());
            assert_eq!(a.abs().lane(i), va.abs());
        }
    }

    #[test]
    fn masks_select_and_combine_per_lane() {
        let x = F32s::from_fn(|i| i as f32);
        let low = x.lt(F32s::splat(8.0));
        let even = Mask::from_fn(|i| i % 2 == 0);
        let picked = (low & !even).select(x, F32s::splat(-1.0));
        for i in 0..F32S_LANES {
            let want = if i < 8 && i % 2 == 1 { i as f32 } else { -1.0 };
            assert_eq!(picked.0[i], want);
        }
        assert_eq!((low | !low), Mask::splat(true));
        assert!(F32s::splat(f32::NAN).is_finite() == Mask::splat(false));
    }
}
