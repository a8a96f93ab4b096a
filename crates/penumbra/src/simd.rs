//! The SIMD levels that the fast paths run at, detected once, and the one way to reach them.
//!
//! Three levels, each one fixed set of x86-64 features:
//! - `baseline`: SSE2, which every x86-64 CPU has (portable scalar code elsewhere);
//! - `avx2`: AVX2, FMA, BMI1, BMI2 and LZCNT (Haswell, Zen 1 and later);
//! - `avx512`: the `avx2` set and AVX-512 F, BW, DQ, VL with POPCNT (Skylake-SP, Zen 4 and
//!   later).
//!
//! [`level`] is the highest level the CPU has, capped by the environment variable
//! `PENUMBRA_SIMD=baseline|avx2|avx512` (for tests and comparisons). Code for the levels is
//! written once (generic over a kernel or lane type, or `#[inline(always)]`) and compiled
//! for each by [`dispatch!`], which runs it through [`Avx2::run`] or [`Avx512::run`]: the only
//! functions that enable a level's features for code around them. Helpers written with
//! intrinsics declare their level with [`avx2_fn!`] or [`avx512_fn!`], so every feature set
//! is spelt here alone. Enabling FMA changes no result: Rust never contracts `a * b + c`
//! into a fused multiply-add.

use std::sync::OnceLock;

/// An instruction-set level, in order: each includes the ones before it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// SSE2 on x86-64; scalar code elsewhere.
    Baseline,
    /// AVX2, FMA, BMI1, BMI2, LZCNT.
    Avx2,
    /// The AVX2 level and AVX-512 F, BW, DQ, VL, POPCNT.
    Avx512,
}

impl Level {
    /// Every level, lowest first.
    pub const ALL: [Level; 3] = [Level::Baseline, Level::Avx2, Level::Avx512];

    /// The level's name as `PENUMBRA_SIMD` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Level::Baseline => "baseline",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
        }
    }

    /// The level that `PENUMBRA_SIMD` names, if any.
    pub fn from_name(name: &str) -> Option<Level> {
        Level::ALL.into_iter().find(|l| l.name() == name)
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The highest level this CPU supports, whatever `PENUMBRA_SIMD` says.
pub fn detected() -> Level {
    static DETECTED: OnceLock<Level> = OnceLock::new();
    *DETECTED.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            use std::is_x86_feature_detected as has;
            let avx2 = has!("avx2") && has!("fma") && has!("bmi1") && has!("bmi2") && has!("lzcnt");
            let avx512 = has!("avx512f")
                && has!("avx512bw")
                && has!("avx512dq")
                && has!("avx512vl")
                && has!("popcnt");
            if avx2 && avx512 {
                Level::Avx512
            } else if avx2 {
                Level::Avx2
            } else {
                Level::Baseline
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        Level::Baseline
    })
}

/// The level that `PENUMBRA_SIMD` asks for: `None` when unset, `Err` with the value when it
/// names no level (then no cap applies; the command line reports it).
pub fn requested() -> Result<Option<Level>, String> {
    match std::env::var("PENUMBRA_SIMD") {
        Err(_) => Ok(None),
        Ok(v) => Level::from_name(&v).map(Some).ok_or(v),
    }
}

/// The level the fast paths run at: [`detected`] capped by `PENUMBRA_SIMD`, read once.
#[inline]
pub fn level() -> Level {
    static LEVEL: OnceLock<Level> = OnceLock::new();
    *LEVEL.get_or_init(|| match requested() {
        Ok(Some(cap)) => detected().min(cap),
        _ => detected(),
    })
}

/// Whether the AVX2 level (or above) runs.
#[inline]
pub fn avx2() -> bool {
    level() >= Level::Avx2
}

/// Whether the AVX-512 level runs.
#[inline]
pub fn avx512() -> bool {
    level() >= Level::Avx512
}

/// Asks the cache for the `lines` 64-byte lines from `x` on: a hint with no effect on
/// results, for loads whose address is known well before they are made (elsewhere a no-op).
#[inline(always)]
pub fn prefetch<T>(x: &T, lines: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        let p = x as *const T as *const i8;
        for k in 0..lines {
            // SAFETY: a prefetch has no architectural effect, whatever the address.
            unsafe {
                use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
                _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64 * k));
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (x, lines);
}

/// Proof that the CPU supports the AVX2 level: its [`Avx2::run`] compiles code for it.
#[derive(Clone, Copy, Debug)]
pub struct Avx2(());

/// Proof that the CPU supports the AVX-512 level (see [`Avx2`]).
#[derive(Clone, Copy, Debug)]
pub struct Avx512(());

impl Avx2 {
    /// The proof, where the level runs.
    #[inline]
    pub fn new() -> Option<Self> {
        avx2().then_some(Avx2(()))
    }

    /// The proof without the check.
    ///
    /// # Safety
    /// The CPU must support the AVX2 level ([`avx2`]).
    #[inline(always)]
    pub unsafe fn new_unchecked() -> Self {
        Avx2(())
    }

    /// Runs `f` compiled for the AVX2 level: whatever `f` inlines is compiled with the
    /// level's features (see [`dispatch!`]).
    #[inline(always)]
    pub fn run<R>(self, f: impl FnOnce() -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt")]
            unsafe fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            // SAFETY: the proof exists only where the CPU has the level.
            unsafe { with_avx2(f) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        f()
    }
}

impl Avx512 {
    /// The proof, where the level runs.
    #[inline]
    pub fn new() -> Option<Self> {
        avx512().then_some(Avx512(()))
    }

    /// The proof without the check.
    ///
    /// # Safety
    /// The CPU must support the AVX-512 level ([`avx512`]).
    #[inline(always)]
    pub unsafe fn new_unchecked() -> Self {
        Avx512(())
    }

    /// Runs `f` compiled for the AVX-512 level (see [`Avx2::run`]).
    #[inline(always)]
    pub fn run<R>(self, f: impl FnOnce() -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(
                enable = "avx2,fma,bmi1,bmi2,lzcnt,avx512f,avx512bw,avx512dq,avx512vl,popcnt"
            )]
            unsafe fn with_avx512<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            // SAFETY: the proof exists only where the CPU has the level.
            unsafe { with_avx512(f) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        f()
    }
}

/// Evaluates an expression compiled for the SIMD level in use ([`level`]).
///
/// `dispatch!(expr)` compiles `expr` once per level; `dispatch!(avx512 => a, avx2 => b,
/// baseline => c)` takes a body per level (a kernel type each, say), and without its
/// `avx512` arm runs the `avx2` body, compiled for AVX2, at the AVX-512 level too. Each
/// body runs in a closure marked `#[inline(always)]` passed to [`Avx2::run`] or
/// [`Avx512::run`], so what it calls must be `#[inline]` or generic to take the level's
/// instructions; `return` inside a body leaves the closure only.
///
/// `dispatch!(call avx2 => f, baseline => g; (args...))` calls `unsafe fn`s directly
/// instead, `f` declared by [`avx2_fn!`]: no closure, so the arguments travel in registers,
/// for the walks that run once per ray and are too short to hide a closure's stores and
/// loads.
macro_rules! dispatch {
    (call avx2 => $avx2:path, baseline => $baseline:path; ($($arg:expr),* $(,)?)) => {
        match $crate::simd::level() {
            #[cfg(target_arch = "x86_64")]
            $crate::simd::Level::Avx512 | $crate::simd::Level::Avx2 => {
                // SAFETY: `level` reports AVX2 or above only where the CPU has AVX2's
                // features, which `avx2_fn!` gave `$avx2`.
                unsafe { $avx2($($arg),*) }
            }
            // SAFETY: the baseline needs nothing beyond the target's own features.
            _ => unsafe { $baseline($($arg),*) },
        }
    };
    (avx512 => $avx512:expr, avx2 => $avx2:expr, baseline => $baseline:expr $(,)?) => {
        match $crate::simd::level() {
            #[cfg(target_arch = "x86_64")]
            $crate::simd::Level::Avx512 => {
                // SAFETY: `level` reports AVX-512 only where the CPU has its features.
                let level = unsafe { $crate::simd::Avx512::new_unchecked() };
                level.run(#[inline(always)] || $avx512)
            }
            #[cfg(target_arch = "x86_64")]
            $crate::simd::Level::Avx2 => {
                // SAFETY: `level` reports AVX2 only where the CPU has its features.
                let level = unsafe { $crate::simd::Avx2::new_unchecked() };
                level.run(#[inline(always)] || $avx2)
            }
            _ => $baseline,
        }
    };
    (avx2 => $avx2:expr, baseline => $baseline:expr $(,)?) => {
        match $crate::simd::level() {
            #[cfg(target_arch = "x86_64")]
            $crate::simd::Level::Avx512 | $crate::simd::Level::Avx2 => {
                // SAFETY: `level` reports AVX2 or above only where the CPU has AVX2's features.
                let level = unsafe { $crate::simd::Avx2::new_unchecked() };
                level.run(#[inline(always)] || $avx2)
            }
            _ => $baseline,
        }
    };
    ($body:expr) => {
        $crate::simd::dispatch!(avx512 => $body, avx2 => $body, baseline => $body)
    };
}
pub(crate) use dispatch;

/// Declares `unsafe fn`s (free or in an `impl`) written with AVX2 intrinsics: each gets
/// the AVX2 level's features and is compiled on x86-64 only. Callers must ensure the CPU
/// has the level ([`avx2`]).
macro_rules! avx2_fn {
    ($(#[$meta:meta])* $vis:vis unsafe fn $name:ident $args:tt $(-> $ret:ty)? $body:block $($more:tt)*) => {
        $(#[$meta])*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt")]
        $vis unsafe fn $name $args $(-> $ret)? $body
        $crate::simd::avx2_fn! { $($more)* }
    };
    () => {};
}
pub(crate) use avx2_fn;

/// [`avx2_fn!`] for AVX-512 intrinsics: the AVX-512 level's features.
macro_rules! avx512_fn {
    ($(#[$meta:meta])* $vis:vis unsafe fn $name:ident $args:tt $(-> $ret:ty)? $body:block $($more:tt)*) => {
        $(#[$meta])*
        #[cfg(target_arch = "x86_64")]
        #[target_feature(
            enable = "avx2,fma,bmi1,bmi2,lzcnt,avx512f,avx512bw,avx512dq,avx512vl,popcnt"
        )]
        $vis unsafe fn $name $args $(-> $ret)? $body
        $crate::simd::avx512_fn! { $($more)* }
    };
    () => {};
}
pub(crate) use avx512_fn;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_are_ordered_and_named_as_the_variable_spells_them() {
        assert!(Level::Baseline < Level::Avx2 && Level::Avx2 < Level::Avx512);
        for l in Level::ALL {
            assert_eq!(Level::from_name(l.name()), Some(l));
        }
        assert_eq!(Level::from_name("sse4"), None);
    }

    #[test]
    fn the_level_in_use_is_at_most_the_detected_one() {
        assert!(level() <= detected());
        if let Ok(Some(cap)) = requested() {
            assert_eq!(level(), detected().min(cap));
        }
    }

    /// Each arm of `dispatch!` runs at its level, and the single-body form gives the same
    /// answer at every level.
    #[test]
    fn dispatch_runs_the_arm_of_the_level_in_use() {
        let arm =
            dispatch!(avx512 => Level::Avx512, avx2 => Level::Avx2, baseline => Level::Baseline);
        #[cfg(target_arch = "x86_64")]
        assert_eq!(arm, level());
        #[cfg(not(target_arch = "x86_64"))]
        assert_eq!(arm, Level::Baseline);
        let two = dispatch!(avx2 => Level::Avx2, baseline => Level::Baseline);
        assert_eq!(two, level().min(Level::Avx2));
        let v = [1.5f32; 37];
        let sum: f32 = dispatch!(v.iter().map(|x| x * 2.0).sum::<f32>());
        assert_eq!(sum, 111.0);
    }
}
