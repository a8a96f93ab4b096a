//! The vector operations of the ray streams, in two instruction sets: AVX-512 (sixteen lanes
//! to a register, masks as bits) and AVX2 (eight lanes, masks as registers of all-ones
//! lanes). The stream code is written once over [`StreamIsa`]; both versions do the same
//! IEEE operations lane by lane (the same comparison predicates, `min`/`max` with the same
//! operand order), so a ray's answer does not depend on the width it was traced at.

use super::super::triangle4::redo_zero_edge_lanes;
use std::arch::x86_64::*;

/// One instruction set's registers and the operations the streams use on them. Every
/// function requires the CPU to support the instruction set (the callers are compiled with
/// it enabled), and pointers must be valid for the lanes read or written.
pub(super) trait StreamIsa {
    /// Lanes per register.
    const LANES: usize;
    /// f32 lanes.
    type F: Copy;
    /// i32 lanes.
    type I: Copy;
    /// A set of lanes.
    type M: Copy;

    unsafe fn splat(x: f32) -> Self::F;
    unsafe fn add(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn sub(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn mul(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn div(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn min(a: Self::F, b: Self::F) -> Self::F;
    unsafe fn max(a: Self::F, b: Self::F) -> Self::F;
    /// |x| (the sign bit cleared).
    unsafe fn abs(x: Self::F) -> Self::F;
    /// x's sign bit with the magnitude of `m` (`m` positive).
    unsafe fn with_sign_of(m: Self::F, x: Self::F) -> Self::F;
    /// Ordered, quiet comparisons: false where either lane is NaN.
    unsafe fn lt(a: Self::F, b: Self::F) -> Self::M;
    unsafe fn le(a: Self::F, b: Self::F) -> Self::M;
    unsafe fn gt(a: Self::F, b: Self::F) -> Self::M;
    unsafe fn ge(a: Self::F, b: Self::F) -> Self::M;
    unsafe fn eq(a: Self::F, b: Self::F) -> Self::M;
    /// `a` in the lanes of `m`, `b` elsewhere.
    unsafe fn select(m: Self::M, a: Self::F, b: Self::F) -> Self::F;
    unsafe fn load(p: *const f32) -> Self::F;
    unsafe fn store(p: *mut f32, x: Self::F);
    /// `base[idx]` in the lanes of `m`, zero elsewhere (other lanes read nothing).
    unsafe fn gather(m: Self::M, idx: Self::I, base: *const f32) -> Self::F;
    /// Eight f32 records, transposed: lane `k` of row `j` is the `j`-th f32 of the 32 bytes
    /// at byte offset `offsets[k]` from `base`, in the lanes of `m` (zero elsewhere, where
    /// the 32 bytes at `base` itself may be read: they must be readable).
    unsafe fn load_records(m: Self::M, offsets: Self::I, base: *const u8) -> [Self::F; 8];
    /// `base[idx] = x` in the lanes of `m` for each `(base, x)` of `rows` (distinct
    /// indices): one scatter of several arrays at the same indices.
    unsafe fn scatter_rows<const N: usize>(
        m: Self::M,
        idx: Self::I,
        rows: [(*mut i32, Self::I); N],
    );
    /// The lanes' bits as integers.
    unsafe fn to_bits(x: Self::F) -> Self::I;
    /// The exact redo of zero edge functions (`triangle4::redo_zero_edge_lanes`).
    unsafe fn redo_zero_edges(uvw: [Self::F; 3], sheared: [Self::F; 6]) -> [Self::F; 3];

    unsafe fn splat_i(x: i32) -> Self::I;
    /// Lane numbers 0, 1, 2, ...
    unsafe fn iota() -> Self::I;
    unsafe fn add_i(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn mul_i(a: Self::I, b: Self::I) -> Self::I;
    unsafe fn eq_i(a: Self::I, b: Self::I) -> Self::M;
    unsafe fn select_i(m: Self::M, a: Self::I, b: Self::I) -> Self::I;
    unsafe fn load_i(p: *const i32) -> Self::I;
    /// The lanes of `m` loaded (the others zero, their memory not read).
    unsafe fn load_i_masked(m: Self::M, p: *const i32) -> Self::I;
    /// The lanes of `x` in `m`, in order, stored from `p`; writes a whole register's worth.
    unsafe fn compress_store_i(p: *mut i32, m: Self::M, x: Self::I);

    /// The first `n` lanes (all for `n >= LANES`).
    unsafe fn first(n: usize) -> Self::M;
    unsafe fn and(a: Self::M, b: Self::M) -> Self::M;
    unsafe fn or(a: Self::M, b: Self::M) -> Self::M;
    /// The lanes as bits, lane k as bit k.
    unsafe fn bits(m: Self::M) -> u32;
}

/// AVX-512F: sixteen lanes.
pub(super) struct Avx512;

impl StreamIsa for Avx512 {
    const LANES: usize = 16;
    type F = __m512;
    type I = __m512i;
    type M = u16;

    #[inline(always)]
    unsafe fn splat(x: f32) -> __m512 {
        _mm512_set1_ps(x)
    }
    #[inline(always)]
    unsafe fn add(a: __m512, b: __m512) -> __m512 {
        _mm512_add_ps(a, b)
    }
    #[inline(always)]
    unsafe fn sub(a: __m512, b: __m512) -> __m512 {
        _mm512_sub_ps(a, b)
    }
    #[inline(always)]
    unsafe fn mul(a: __m512, b: __m512) -> __m512 {
        _mm512_mul_ps(a, b)
    }
    #[inline(always)]
    unsafe fn div(a: __m512, b: __m512) -> __m512 {
        _mm512_div_ps(a, b)
    }
    #[inline(always)]
    unsafe fn min(a: __m512, b: __m512) -> __m512 {
        _mm512_min_ps(a, b)
    }
    #[inline(always)]
    unsafe fn max(a: __m512, b: __m512) -> __m512 {
        _mm512_max_ps(a, b)
    }
    #[inline(always)]
    unsafe fn abs(x: __m512) -> __m512 {
        _mm512_castsi512_ps(_mm512_and_si512(
            _mm512_castps_si512(x),
            _mm512_set1_epi32(i32::MAX),
        ))
    }
    #[inline(always)]
    unsafe fn with_sign_of(m: __m512, x: __m512) -> __m512 {
        let sign = _mm512_and_si512(_mm512_castps_si512(x), _mm512_set1_epi32(i32::MIN));
        _mm512_castsi512_ps(_mm512_or_si512(sign, _mm512_castps_si512(m)))
    }
    #[inline(always)]
    unsafe fn lt(a: __m512, b: __m512) -> u16 {
        _mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn le(a: __m512, b: __m512) -> u16 {
        _mm512_cmp_ps_mask::<_CMP_LE_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn gt(a: __m512, b: __m512) -> u16 {
        _mm512_cmp_ps_mask::<_CMP_GT_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn ge(a: __m512, b: __m512) -> u16 {
        _mm512_cmp_ps_mask::<_CMP_GE_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn eq(a: __m512, b: __m512) -> u16 {
        _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn select(m: u16, a: __m512, b: __m512) -> __m512 {
        _mm512_mask_mov_ps(b, m, a)
    }
    #[inline(always)]
    unsafe fn load(p: *const f32) -> __m512 {
        _mm512_loadu_ps(p)
    }
    #[inline(always)]
    unsafe fn store(p: *mut f32, x: __m512) {
        _mm512_storeu_ps(p, x)
    }
    #[inline(always)]
    unsafe fn gather(m: u16, idx: __m512i, base: *const f32) -> __m512 {
        _mm512_mask_i32gather_ps::<4>(_mm512_setzero_ps(), m, idx, base as *const _)
    }
    #[inline(always)]
    unsafe fn load_records(m: u16, offsets: __m512i, base: *const u8) -> [__m512; 8] {
        std::array::from_fn(|j| {
            let at = _mm512_add_epi32(offsets, _mm512_set1_epi32(4 * j as i32));
            _mm512_mask_i32gather_ps::<1>(_mm512_setzero_ps(), m, at, base as *const _)
        })
    }
    #[inline(always)]
    unsafe fn scatter_rows<const N: usize>(m: u16, idx: __m512i, rows: [(*mut i32, __m512i); N]) {
        for (base, x) in rows {
            _mm512_mask_i32scatter_epi32::<4>(base as *mut _, m, idx, x)
        }
    }
    #[inline(always)]
    unsafe fn to_bits(x: __m512) -> __m512i {
        _mm512_castps_si512(x)
    }
    #[inline(always)]
    unsafe fn redo_zero_edges(uvw: [__m512; 3], sheared: [__m512; 6]) -> [__m512; 3] {
        redo_zero_edge_lanes(uvw, sheared)
    }
    #[inline(always)]
    unsafe fn splat_i(x: i32) -> __m512i {
        _mm512_set1_epi32(x)
    }
    #[inline(always)]
    unsafe fn iota() -> __m512i {
        _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
    }
    #[inline(always)]
    unsafe fn add_i(a: __m512i, b: __m512i) -> __m512i {
        _mm512_add_epi32(a, b)
    }
    #[inline(always)]
    unsafe fn mul_i(a: __m512i, b: __m512i) -> __m512i {
        _mm512_mullo_epi32(a, b)
    }
    #[inline(always)]
    unsafe fn eq_i(a: __m512i, b: __m512i) -> u16 {
        _mm512_cmpeq_epi32_mask(a, b)
    }
    #[inline(always)]
    unsafe fn select_i(m: u16, a: __m512i, b: __m512i) -> __m512i {
        _mm512_mask_mov_epi32(b, m, a)
    }
    #[inline(always)]
    unsafe fn load_i(p: *const i32) -> __m512i {
        _mm512_loadu_si512(p as *const _)
    }
    #[inline(always)]
    unsafe fn load_i_masked(m: u16, p: *const i32) -> __m512i {
        _mm512_maskz_loadu_epi32(m, p as *const _)
    }
    #[inline(always)]
    unsafe fn compress_store_i(p: *mut i32, m: u16, x: __m512i) {
        // Compressed in a register and stored whole: a masked compressing store is slow on
        // some CPUs (microcoded on AMD Zen 4).
        _mm512_storeu_si512(p as *mut _, _mm512_maskz_compress_epi32(m, x))
    }
    #[inline(always)]
    unsafe fn first(n: usize) -> u16 {
        if n >= 16 {
            u16::MAX
        } else {
            ((1u32 << n) - 1) as u16
        }
    }
    #[inline(always)]
    unsafe fn and(a: u16, b: u16) -> u16 {
        a & b
    }
    #[inline(always)]
    unsafe fn or(a: u16, b: u16) -> u16 {
        a | b
    }
    #[inline(always)]
    unsafe fn bits(m: u16) -> u32 {
        m as u32
    }
}

/// AVX2: eight lanes; a mask is a register whose lanes are all ones or all zeros.
pub(super) struct Avx2;

/// For each set of eight lanes (as bits), the lane numbers of the set in order: the
/// permutation that compacts them (AVX2 has no compressing instruction).
static COMPACT8: [[i32; 8]; 256] = compact8();

const fn compact8() -> [[i32; 8]; 256] {
    let mut table = [[0i32; 8]; 256];
    let mut bits = 0;
    while bits < 256 {
        let (mut lane, mut n) = (0, 0);
        while lane < 8 {
            if bits & (1 << lane) != 0 {
                table[bits][n] = lane;
                n += 1;
            }
            lane += 1;
        }
        bits += 1;
    }
    table
}

/// `base[idx] = x` in the lanes of `m` for each `(base, x)` of `rows`, lane by lane (AVX2
/// has no scattering store): one pass over the lanes for all rows, the values moved as
/// integers so that every bit pattern is kept.
#[inline(always)]
unsafe fn scatter8<const N: usize>(m: __m256, idx: __m256i, rows: [(*mut i32, __m256i); N]) {
    let mut at = [0i32; 8];
    _mm256_storeu_si256(at.as_mut_ptr() as *mut _, idx);
    let mut values = [[0i32; 8]; N];
    for (v, (_, x)) in values.iter_mut().zip(rows) {
        _mm256_storeu_si256(v.as_mut_ptr() as *mut _, x);
    }
    let mut bits = _mm256_movemask_ps(m) as u32;
    while bits != 0 {
        let k = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        let i = at[k] as usize;
        for (v, (base, _)) in values.iter().zip(rows) {
            *base.add(i) = v[k];
        }
    }
}

/// The 8x8 transpose of `r` (row `k` lane `j` to row `j` lane `k`).
#[inline(always)]
unsafe fn transpose8(r: [__m256; 8]) -> [__m256; 8] {
    let t = [
        _mm256_unpacklo_ps(r[0], r[1]),
        _mm256_unpackhi_ps(r[0], r[1]),
        _mm256_unpacklo_ps(r[2], r[3]),
        _mm256_unpackhi_ps(r[2], r[3]),
        _mm256_unpacklo_ps(r[4], r[5]),
        _mm256_unpackhi_ps(r[4], r[5]),
        _mm256_unpacklo_ps(r[6], r[7]),
        _mm256_unpackhi_ps(r[6], r[7]),
    ];
    let u = [
        _mm256_shuffle_ps::<0x44>(t[0], t[2]),
        _mm256_shuffle_ps::<0xEE>(t[0], t[2]),
        _mm256_shuffle_ps::<0x44>(t[1], t[3]),
        _mm256_shuffle_ps::<0xEE>(t[1], t[3]),
        _mm256_shuffle_ps::<0x44>(t[4], t[6]),
        _mm256_shuffle_ps::<0xEE>(t[4], t[6]),
        _mm256_shuffle_ps::<0x44>(t[5], t[7]),
        _mm256_shuffle_ps::<0xEE>(t[5], t[7]),
    ];
    [
        _mm256_permute2f128_ps::<0x20>(u[0], u[4]),
        _mm256_permute2f128_ps::<0x20>(u[1], u[5]),
        _mm256_permute2f128_ps::<0x20>(u[2], u[6]),
        _mm256_permute2f128_ps::<0x20>(u[3], u[7]),
        _mm256_permute2f128_ps::<0x31>(u[0], u[4]),
        _mm256_permute2f128_ps::<0x31>(u[1], u[5]),
        _mm256_permute2f128_ps::<0x31>(u[2], u[6]),
        _mm256_permute2f128_ps::<0x31>(u[3], u[7]),
    ]
}

impl StreamIsa for Avx2 {
    const LANES: usize = 8;
    type F = __m256;
    type I = __m256i;
    type M = __m256;

    #[inline(always)]
    unsafe fn splat(x: f32) -> __m256 {
        _mm256_set1_ps(x)
    }
    #[inline(always)]
    unsafe fn add(a: __m256, b: __m256) -> __m256 {
        _mm256_add_ps(a, b)
    }
    #[inline(always)]
    unsafe fn sub(a: __m256, b: __m256) -> __m256 {
        _mm256_sub_ps(a, b)
    }
    #[inline(always)]
    unsafe fn mul(a: __m256, b: __m256) -> __m256 {
        _mm256_mul_ps(a, b)
    }
    #[inline(always)]
    unsafe fn div(a: __m256, b: __m256) -> __m256 {
        _mm256_div_ps(a, b)
    }
    #[inline(always)]
    unsafe fn min(a: __m256, b: __m256) -> __m256 {
        _mm256_min_ps(a, b)
    }
    #[inline(always)]
    unsafe fn max(a: __m256, b: __m256) -> __m256 {
        _mm256_max_ps(a, b)
    }
    #[inline(always)]
    unsafe fn abs(x: __m256) -> __m256 {
        _mm256_andnot_ps(_mm256_set1_ps(-0.0), x)
    }
    #[inline(always)]
    unsafe fn with_sign_of(m: __m256, x: __m256) -> __m256 {
        _mm256_or_ps(_mm256_and_ps(_mm256_set1_ps(-0.0), x), m)
    }
    #[inline(always)]
    unsafe fn lt(a: __m256, b: __m256) -> __m256 {
        _mm256_cmp_ps::<_CMP_LT_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn le(a: __m256, b: __m256) -> __m256 {
        _mm256_cmp_ps::<_CMP_LE_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn gt(a: __m256, b: __m256) -> __m256 {
        _mm256_cmp_ps::<_CMP_GT_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn ge(a: __m256, b: __m256) -> __m256 {
        _mm256_cmp_ps::<_CMP_GE_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn eq(a: __m256, b: __m256) -> __m256 {
        _mm256_cmp_ps::<_CMP_EQ_OQ>(a, b)
    }
    #[inline(always)]
    unsafe fn select(m: __m256, a: __m256, b: __m256) -> __m256 {
        _mm256_blendv_ps(b, a, m)
    }
    #[inline(always)]
    unsafe fn load(p: *const f32) -> __m256 {
        _mm256_loadu_ps(p)
    }
    #[inline(always)]
    unsafe fn store(p: *mut f32, x: __m256) {
        _mm256_storeu_ps(p, x)
    }
    #[inline(always)]
    unsafe fn gather(m: __m256, idx: __m256i, base: *const f32) -> __m256 {
        _mm256_mask_i32gather_ps::<4>(_mm256_setzero_ps(), base, idx, m)
    }
    #[inline(always)]
    unsafe fn load_records(m: __m256, offsets: __m256i, base: *const u8) -> [__m256; 8] {
        // Eight whole-record loads and a transpose: on Zen 3 a gather of eight lanes costs
        // about as much as the eight loads, and a record needed eight gathers.
        // Lanes outside `m` read the record at `base` (offset 0).
        let offsets = _mm256_and_si256(offsets, _mm256_castps_si256(m));
        let mut at = [0i32; 8];
        _mm256_storeu_si256(at.as_mut_ptr() as *mut _, offsets);
        let rows: [__m256; 8] =
            std::array::from_fn(|k| _mm256_loadu_ps(base.add(at[k] as usize) as *const f32));
        transpose8(rows).map(|row| _mm256_and_ps(row, m))
    }
    #[inline(always)]
    unsafe fn scatter_rows<const N: usize>(
        m: __m256,
        idx: __m256i,
        rows: [(*mut i32, __m256i); N],
    ) {
        scatter8(m, idx, rows)
    }
    #[inline(always)]
    unsafe fn to_bits(x: __m256) -> __m256i {
        _mm256_castps_si256(x)
    }
    #[inline(always)]
    unsafe fn redo_zero_edges(uvw: [__m256; 3], sheared: [__m256; 6]) -> [__m256; 3] {
        redo_zero_edge_lanes(uvw, sheared)
    }
    #[inline(always)]
    unsafe fn splat_i(x: i32) -> __m256i {
        _mm256_set1_epi32(x)
    }
    #[inline(always)]
    unsafe fn iota() -> __m256i {
        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)
    }
    #[inline(always)]
    unsafe fn add_i(a: __m256i, b: __m256i) -> __m256i {
        _mm256_add_epi32(a, b)
    }
    #[inline(always)]
    unsafe fn mul_i(a: __m256i, b: __m256i) -> __m256i {
        _mm256_mullo_epi32(a, b)
    }
    #[inline(always)]
    unsafe fn eq_i(a: __m256i, b: __m256i) -> __m256 {
        _mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b))
    }
    #[inline(always)]
    unsafe fn select_i(m: __m256, a: __m256i, b: __m256i) -> __m256i {
        _mm256_castps_si256(_mm256_blendv_ps(
            _mm256_castsi256_ps(b),
            _mm256_castsi256_ps(a),
            m,
        ))
    }
    #[inline(always)]
    unsafe fn load_i(p: *const i32) -> __m256i {
        _mm256_loadu_si256(p as *const _)
    }
    #[inline(always)]
    unsafe fn load_i_masked(m: __m256, p: *const i32) -> __m256i {
        _mm256_maskload_epi32(p, _mm256_castps_si256(m))
    }
    #[inline(always)]
    unsafe fn compress_store_i(p: *mut i32, m: __m256, x: __m256i) {
        let order = _mm256_loadu_si256(COMPACT8[Self::bits(m) as usize].as_ptr() as *const _);
        _mm256_storeu_si256(p as *mut _, _mm256_permutevar8x32_epi32(x, order))
    }
    #[inline(always)]
    unsafe fn first(n: usize) -> __m256 {
        let count = _mm256_set1_epi32(n.min(8) as i32);
        _mm256_castsi256_ps(_mm256_cmpgt_epi32(count, Self::iota()))
    }
    #[inline(always)]
    unsafe fn and(a: __m256, b: __m256) -> __m256 {
        _mm256_and_ps(a, b)
    }
    #[inline(always)]
    unsafe fn or(a: __m256, b: __m256) -> __m256 {
        _mm256_or_ps(a, b)
    }
    #[inline(always)]
    unsafe fn bits(m: __m256) -> u32 {
        _mm256_movemask_ps(m) as u32
    }
}
