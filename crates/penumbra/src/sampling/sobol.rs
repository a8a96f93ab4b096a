//! Owen-scrambled Sobol points (Burley 2020, "Practical Hash-based Owen Scrambling").
//!
//! Only the first two Sobol dimensions are used, a (0,2)-sequence: every power-of-two prefix
//! of it is stratified in every elementary interval. Higher dimensions are "padded": each
//! pair of dimensions draws from the same 2D sequence with its own index shuffle and its own
//! scramble, which decorrelates the pairs while keeping each pair's stratification.

/// Sobol dimension 0 (van der Corput): the bits of `index` reversed.
#[cfg(test)]
fn sobol_dim0(index: u32) -> u32 {
    index.reverse_bits()
}

/// Sobol dimension 1 (all direction numbers m_k = 1), bit by bit.
const fn sobol_dim1_bits(mut index: u32) -> u32 {
    let mut result = 0;
    let mut v = 1u32 << 31;
    while index != 0 {
        if index & 1 != 0 {
            result ^= v;
        }
        index >>= 1;
        v ^= v >> 1;
    }
    result
}

/// `sobol_dim1_bits` of each byte value at each byte position (with `reversed`, seen through
/// bit reversal on both sides: `rev(dim1(rev(x)))`). Both maps are linear over GF(2), so the
/// result for any input is the XOR of its bytes' entries ([`by_bytes`]).
const fn dim1_table(reversed: bool) -> [[u32; 256]; 4] {
    let mut t = [[0u32; 256]; 4];
    let mut k = 0;
    while k < 4 {
        let mut b = 0;
        while b < 256 {
            let x = (b as u32) << (8 * k);
            t[k][b] = if reversed {
                sobol_dim1_bits(x.reverse_bits()).reverse_bits()
            } else {
                sobol_dim1_bits(x)
            };
            b += 1;
        }
        k += 1;
    }
    t
}

/// A GF(2)-linear map of `x`, by its per-byte table.
#[inline]
fn by_bytes(table: &[[u32; 256]; 4], x: u32) -> u32 {
    let b = x.to_le_bytes();
    table[0][b[0] as usize]
        ^ table[1][b[1] as usize]
        ^ table[2][b[2] as usize]
        ^ table[3][b[3] as usize]
}

/// Sobol dimension 1, by table.
#[cfg(test)]
fn sobol_dim1(index: u32) -> u32 {
    static DIM1_BYTES: [[u32; 256]; 4] = dim1_table(false);
    by_bytes(&DIM1_BYTES, index)
}

/// Laine and Karras' hash that acts as a base-2 Owen scramble on the reversed bits.
#[inline]
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Nested uniform (Owen) scramble of a 32-bit fixed-point fraction.
#[cfg(test)]
fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}

#[inline]
fn to_unit(x: u32) -> f32 {
    // 24 bits: the largest value stays below one.
    (x >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// The index shuffle's and the two scrambles' seeds, from a well-mixed 64-bit seed.
#[inline]
fn seeds(seed: u64) -> (u32, u32, u32) {
    let third = (seed ^ (seed >> 29)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    (seed as u32, (seed >> 32) as u32, (third >> 32) as u32)
}

/// `sobol_dim1` seen through bit reversal on both sides, `rev(dim1(rev(a)))`.
#[inline]
fn sobol_dim1_reversed(a: u32) -> u32 {
    static DIM1_REVERSED_BYTES: [[u32; 256]; 4] = dim1_table(true);
    by_bytes(&DIM1_REVERSED_BYTES, a)
}

/// A sample index prepared for drawing many dimensions: its bits reversed once.
///
/// Bit reversal has no instruction on baseline x86-64 (about 16 instructions each), and the
/// plain composition of shuffle, Sobol dimension and scramble reverses five times per point.
/// Here the point is computed in reversed form: three reversals for a 2D point, two for 1D,
/// bit for bit the same numbers as [`sobol_2d`] and [`sobol_1d`] (tested).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SobolIndex {
    reversed: u32,
}

impl SobolIndex {
    /// The prepared form of `index`.
    #[inline]
    pub fn new(index: u32) -> Self {
        SobolIndex {
            reversed: index.reverse_bits(),
        }
    }

    /// The shuffled index `i = owen_scramble(index, shuffle)`, reversed: `rev(i)`.
    #[inline]
    fn shuffled_reversed(self, shuffle: u32) -> u32 {
        laine_karras(self.reversed, shuffle)
    }

    /// [`sobol_2d`] of this index.
    #[inline]
    pub fn point_2d(self, seed: u64) -> [f32; 2] {
        let (shuffle, sx, sy) = seeds(seed);
        let a = self.shuffled_reversed(shuffle);
        // x = owen(dim0(i)) = rev(LK(rev(rev(i)))) = rev(LK(i)), i = rev(a).
        let x = laine_karras(a.reverse_bits(), sx).reverse_bits();
        // y = owen(dim1(i)) = rev(LK(rev(dim1(rev(a))))).
        let y = laine_karras(sobol_dim1_reversed(a), sy).reverse_bits();
        [to_unit(x), to_unit(y)]
    }

    /// [`sobol_1d`] of this index.
    #[inline]
    pub fn point_1d(self, seed: u64) -> f32 {
        let (shuffle, sx, _) = seeds(seed);
        let a = self.shuffled_reversed(shuffle);
        to_unit(laine_karras(a.reverse_bits(), sx).reverse_bits())
    }
}

/// Point `index` of the scrambled, shuffled 2D sequence selected by `seed`: the definition,
/// composed step by step ([`SobolIndex::point_2d`] computes the same faster).
#[cfg(test)]
fn sobol_2d(index: u32, seed: u64) -> [f32; 2] {
    let (shuffle, sx, sy) = seeds(seed);
    let i = owen_scramble(index, shuffle);
    [
        to_unit(owen_scramble(sobol_dim0(i), sx)),
        to_unit(owen_scramble(sobol_dim1(i), sy)),
    ]
}

/// Point `index` of the scrambled, shuffled 1D sequence selected by `seed` (the definition).
#[cfg(test)]
fn sobol_1d(index: u32, seed: u64) -> f32 {
    let (shuffle, sx, _) = seeds(seed);
    to_unit(owen_scramble(sobol_dim0(owen_scramble(index, shuffle)), sx))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unscrambled_dimensions_are_the_sobol_sequence() {
        // The first points of Sobol's (0,2)-sequence.
        let x: Vec<f64> = (0..4)
            .map(|i| sobol_dim0(i) as f64 / 2f64.powi(32))
            .collect();
        let y: Vec<f64> = (0..4)
            .map(|i| sobol_dim1(i) as f64 / 2f64.powi(32))
            .collect();
        assert_eq!(x, [0.0, 0.5, 0.25, 0.75]);
        assert_eq!(y, [0.0, 0.5, 0.75, 0.25]);
    }

    #[test]
    fn the_table_matches_the_bitwise_generator() {
        let mut rng = crate::sampling::Pcg32::new(1, 2);
        for _ in 0..10_000 {
            let i = rng.next_u32();
            assert_eq!(sobol_dim1(i), sobol_dim1_bits(i));
            let r = sobol_dim1_bits(i.reverse_bits()).reverse_bits();
            assert_eq!(sobol_dim1_reversed(i), r);
        }
    }

    #[test]
    fn every_power_of_two_prefix_is_stratified() {
        // (0,2)-sequence property, kept by Owen scrambling and the index shuffle: the first
        // 2^k points put exactly one point in each of the 2^k elementary intervals of every
        // shape (2^a x 2^b cells with a + b = k).
        for seed in [1u64, 99, 12345] {
            for k in 0..=8u32 {
                let n = 1u32 << k;
                let pts: Vec<[f32; 2]> = (0..n).map(|i| sobol_2d(i, seed)).collect();
                for a in 0..=k {
                    let (cx, cy) = (1u32 << a, 1u32 << (k - a));
                    let mut cells = vec![0u32; n as usize];
                    for p in &pts {
                        let (i, j) = ((p[0] * cx as f32) as u32, (p[1] * cy as f32) as u32);
                        cells[(j * cx + i) as usize] += 1;
                    }
                    assert!(cells.iter().all(|&c| c == 1), "seed {seed} k {k} a {a}");
                }
                let mut xs: Vec<u32> = (0..n)
                    .map(|i| (sobol_1d(i, seed) * n as f32) as u32)
                    .collect();
                xs.sort();
                assert_eq!(xs, (0..n).collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn seeds_decorrelate_pairs() {
        let (s1, s2) = (crate::sampling::hash(1, 1), crate::sampling::hash(2, 1));
        let a: Vec<[f32; 2]> = (0..16).map(|i| sobol_2d(i, s1)).collect();
        let b: Vec<[f32; 2]> = (0..16).map(|i| sobol_2d(i, s2)).collect();
        assert_ne!(a, b);
    }

    #[test]
    fn the_prepared_index_gives_the_definition_bit_for_bit() {
        let mut rng = crate::sampling::Pcg32::new(3, 4);
        for k in 0..20_000u32 {
            // Small indices (the ones used) and arbitrary ones.
            let index = if k < 10_000 { k } else { rng.next_u32() };
            let seed = crate::sampling::hash(rng.next_u32() as u64, k as u64);
            let p = SobolIndex::new(index);
            assert_eq!(
                p.point_2d(seed).map(f32::to_bits),
                sobol_2d(index, seed).map(f32::to_bits)
            );
            assert_eq!(p.point_1d(seed).to_bits(), sobol_1d(index, seed).to_bits());
        }
    }
}
