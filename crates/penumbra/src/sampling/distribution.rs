//! Piecewise-constant distributions on [0, 1) and [0, 1)^2, sampled by inverting their
//! cumulative distribution (pbrt-v4, sec. A.4.2 and A.5.1): `n` equal segments, each with a
//! non-negative value, drawn in proportion to it and uniformly within it.
//!
//! A function that is zero everywhere (no segment with a positive value) is sampled
//! uniformly, with density 1, so that a sample and the density of its point always agree;
//! its [`Distribution1D::integral`] stays 0, so that in two dimensions a zero row has
//! probability 0 and is never drawn.

use crate::math::Vec2;

/// The largest `f32` below 1: samples stay inside [0, 1).
pub(crate) const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// A segment value as the distributions use it: NaN, negative and infinite values count as 0,
/// as they have no meaning as a density.
#[inline]
fn sanitised(v: f32) -> f32 {
    if v.is_finite() && v > 0.0 {
        v
    } else {
        0.0
    }
}

/// Fills `cdf` (`func.len() + 1` entries, from exactly 0 to exactly 1) for the segment values
/// `func` and returns their integral over [0, 1) (the mean value). Summed in f64, so that the
/// cumulative sums do not drift over many segments; a zero function gets the uniform `cdf`.
fn fill_cdf(func: &[f32], cdf: &mut [f32]) -> f32 {
    debug_assert_eq!(cdf.len(), func.len() + 1);
    let n = func.len();
    let total: f64 = func.iter().map(|&v| v as f64).sum();
    cdf[0] = 0.0;
    let mut running = 0.0f64;
    for (i, &v) in func.iter().enumerate() {
        running += if total > 0.0 { v as f64 } else { 1.0 };
        let denominator = if total > 0.0 { total } else { n as f64 };
        cdf[i + 1] = (running / denominator) as f32;
    }
    cdf[n] = 1.0;
    (total / n as f64) as f32
}

/// Entries of a cumulative distribution per entry of its index ([`coarse_of`]).
const COARSE_STRIDE: usize = 32;

/// Every [`COARSE_STRIDE`]-th entry of `cdf`, from the first: an index small enough to stay
/// in cache, so that a search reads two or three lines of a large `cdf` instead of one per
/// halving (an environment map's rows are 4 KiB each and drawn at random).
fn coarse_of(cdf: &[f32]) -> Vec<f32> {
    cdf.iter().step_by(COARSE_STRIDE).copied().collect()
}

/// `u` within [0, 1) (NaN to 0), as a draw's number is used.
#[inline]
fn unit(u: f32) -> f32 {
    if u > 0.0 {
        u.min(ONE_MINUS_EPSILON)
    } else {
        0.0
    }
}

/// The first step of finding the entries of a non-decreasing `cdf` at or below `u`: how
/// many of the index `coarse`'s entries are (at least 1, as `cdf[0]` is 0).
#[inline]
fn coarse_entries_at_or_below(coarse: &[f32], u: f32) -> usize {
    coarse.partition_point(|&c| c <= u).max(1)
}

/// The second step: the number of leading entries of `cdf` at or below `u` (as
/// `partition_point` finds it) from `k`, the first step's answer.
#[inline]
fn entries_at_or_below_from(cdf: &[f32], k: usize, u: f32) -> usize {
    // coarse[k - 1] = cdf[(k - 1) B] <= u, and cdf[k B] > u where that entry exists.
    let lo = (k - 1) * COARSE_STRIDE + 1;
    let hi = (k * COARSE_STRIDE).min(cdf.len());
    lo + cdf[lo..hi].partition_point(|&c| c <= u)
}

/// Both steps: the number of leading entries of `cdf` at or below `u`.
#[inline]
fn entries_at_or_below(cdf: &[f32], coarse: &[f32], u: f32) -> usize {
    entries_at_or_below_from(cdf, coarse_entries_at_or_below(coarse, u), u)
}

/// The point that `u` (in [0, 1)) draws from the segments `func` with cumulative
/// distribution `cdf` and integral `integral`, `entries` of `cdf` being at or below `u`:
/// (point, density there, segment).
#[inline]
fn segment_point(
    func: &[f32],
    cdf: &[f32],
    integral: f32,
    u: f32,
    entries: usize,
) -> (f32, f32, usize) {
    let n = func.len();
    // The last segment whose start is at or below `u`: `cdf[i] <= u < cdf[i + 1]`, so a
    // segment of zero width (a zero value) is never chosen.
    let i = (entries - 1).min(n - 1);
    let width = cdf[i + 1] - cdf[i];
    let within = if width > 0.0 {
        ((u - cdf[i]) / width).min(ONE_MINUS_EPSILON)
    } else {
        0.0
    };
    let x = ((i as f32 + within) / n as f32).min(ONE_MINUS_EPSILON);
    (x, segment_pdf(func, integral, i), i)
}

/// Draws a point of [0, 1) from the segments `func` with cumulative distribution `cdf`
/// (indexed by `coarse`) and integral `integral`: (point, density there, segment).
#[inline]
fn sample_segments(
    func: &[f32],
    (cdf, coarse): (&[f32], &[f32]),
    integral: f32,
    u: f32,
) -> (f32, f32, usize) {
    let u = unit(u);
    segment_point(func, cdf, integral, u, entries_at_or_below(cdf, coarse, u))
}

/// The density of segment `i`: its value over the integral, or 1 for a zero function.
#[inline]
fn segment_pdf(func: &[f32], integral: f32, i: usize) -> f32 {
    if integral > 0.0 {
        func[i] / integral
    } else {
        1.0
    }
}

/// The segment of `n` that holds `x` (points outside [0, 1) go to the nearest end).
#[inline]
fn segment_of(x: f32, n: usize) -> usize {
    // `as usize` maps NaN and negative values to 0.
    ((x * n as f32) as usize).min(n - 1)
}

/// A piecewise-constant density on [0, 1) of `n` equal segments.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution1D {
    /// The segment values (sanitised: non-negative and finite).
    func: Vec<f32>,
    /// `n + 1` cumulative probabilities, from 0 to 1.
    cdf: Vec<f32>,
    /// Its index ([`coarse_of`]).
    coarse: Vec<f32>,
    /// The mean of `func`: its integral over [0, 1).
    integral: f32,
}

impl Distribution1D {
    /// The distribution proportional to `func` (one value per segment; NaN, negative and
    /// infinite values count as 0). Panics when `func` is empty: a distribution needs a
    /// segment.
    pub fn new(func: &[f32]) -> Self {
        assert!(
            !func.is_empty(),
            "a distribution needs at least one segment"
        );
        let func: Vec<f32> = func.iter().map(|&v| sanitised(v)).collect();
        let mut cdf = vec![0.0; func.len() + 1];
        let integral = fill_cdf(&func, &mut cdf);
        Distribution1D {
            func,
            coarse: coarse_of(&cdf),
            cdf,
            integral,
        }
    }

    /// The number of segments.
    pub fn len(&self) -> usize {
        self.func.len()
    }

    /// Always false: a distribution has at least one segment.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The integral of the function over [0, 1) (0 for a zero function).
    pub fn integral(&self) -> f32 {
        self.integral
    }

    /// The segment values, sanitised.
    pub fn func(&self) -> &[f32] {
        &self.func
    }

    /// The `n + 1` cumulative probabilities, from exactly 0 to exactly 1.
    pub fn cdf(&self) -> &[f32] {
        &self.cdf
    }

    /// A point of [0, 1) drawn with `u` in [0, 1): (point, density there, its segment).
    #[inline]
    pub fn sample_continuous(&self, u: f32) -> (f32, f32, usize) {
        sample_segments(&self.func, (&self.cdf, &self.coarse), self.integral, u)
    }

    /// A segment drawn with `u` in [0, 1), with its probability.
    #[inline]
    pub fn sample_discrete(&self, u: f32) -> (usize, f32) {
        let (_, _, i) = self.sample_continuous(u);
        (i, self.discrete_probability(i))
    }

    /// The probability of drawing segment `i` (0 for an `i` past the end).
    #[inline]
    pub fn discrete_probability(&self, i: usize) -> f32 {
        if i >= self.func.len() {
            return 0.0;
        }
        self.cdf[i + 1] - self.cdf[i]
    }

    /// The density at `x` (the nearest end's for points outside [0, 1)).
    #[inline]
    pub fn pdf(&self, x: f32) -> f32 {
        segment_pdf(&self.func, self.integral, segment_of(x, self.func.len()))
    }

    /// Bytes held on the heap.
    pub fn memory_bytes(&self) -> usize {
        (self.func.capacity() + self.cdf.capacity() + self.coarse.capacity())
            * std::mem::size_of::<f32>()
    }
}

/// A piecewise-constant density on [0, 1)^2 of `nu x nv` equal cells: a row `v` is drawn
/// from the marginal density of the rows, then a point `u` of it from that row's density.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2D {
    /// Cells per row.
    nu: usize,
    /// Cell values, row by row (`nv` rows of `nu`), sanitised.
    func: Vec<f32>,
    /// Each row's cumulative distribution, `nu + 1` entries a row.
    row_cdf: Vec<f32>,
    /// Their indices ([`coarse_of`]), [`Distribution2D::coarse_len`] entries a row.
    row_coarse: Vec<f32>,
    /// The rows, weighted by their integrals.
    marginal: Distribution1D,
}

impl Distribution2D {
    /// The distribution proportional to `func`, `nv` rows of `nu` values (row `j` covers
    /// `v` in [j / nv, (j + 1) / nv)); NaN, negative and infinite values count as 0. Panics
    /// when `nu` or `nv` is 0 or `func` does not hold `nu * nv` values.
    pub fn new(func: &[f32], nu: usize, nv: usize) -> Self {
        assert!(nu > 0 && nv > 0, "a distribution needs at least one cell");
        assert_eq!(func.len(), nu * nv, "{nu} x {nv} cells");
        let func: Vec<f32> = func.iter().map(|&v| sanitised(v)).collect();
        let mut row_cdf = vec![0.0; (nu + 1) * nv];
        let row_integral: Vec<f32> = func
            .chunks_exact(nu)
            .zip(row_cdf.chunks_exact_mut(nu + 1))
            .map(|(row, cdf)| fill_cdf(row, cdf))
            .collect();
        let row_coarse = row_cdf.chunks_exact(nu + 1).flat_map(coarse_of).collect();
        Distribution2D {
            nu,
            func,
            row_cdf,
            row_coarse,
            marginal: Distribution1D::new(&row_integral),
        }
    }

    /// Cells per row.
    pub fn nu(&self) -> usize {
        self.nu
    }

    /// Rows.
    pub fn nv(&self) -> usize {
        self.marginal.len()
    }

    /// The integral of the function over [0, 1)^2 (0 for a zero function).
    pub fn integral(&self) -> f32 {
        self.marginal.integral()
    }

    /// The cell values, row by row, sanitised.
    pub fn func(&self) -> &[f32] {
        &self.func
    }

    /// Each row's cumulative distribution, `nu + 1` entries a row.
    pub fn row_cdfs(&self) -> &[f32] {
        &self.row_cdf
    }

    /// The distribution of the rows (its values are the rows' integrals).
    pub fn marginal(&self) -> &Distribution1D {
        &self.marginal
    }

    /// Entries of a row's index: one per [`COARSE_STRIDE`] of its `nu + 1` cdf entries.
    #[inline]
    fn coarse_len(&self) -> usize {
        self.nu / COARSE_STRIDE + 1
    }

    /// Row `j`'s values and cumulative distribution with its index.
    #[inline]
    fn row(&self, j: usize) -> (&[f32], (&[f32], &[f32])) {
        let (nu, c) = (self.nu, self.coarse_len());
        (
            &self.func[j * nu..(j + 1) * nu],
            (
                &self.row_cdf[j * (nu + 1)..(j + 1) * (nu + 1)],
                &self.row_coarse[j * c..(j + 1) * c],
            ),
        )
    }

    /// A point of [0, 1)^2 drawn with `u` in [0, 1)^2 (`u.y` picks the row, `u.x` the point
    /// in it): (point, density there).
    #[inline]
    pub fn sample_continuous(&self, u: Vec2) -> (Vec2, f32) {
        let (v, pdf_v, j) = self.marginal.sample_continuous(u.y);
        let (func, cdf) = self.row(j);
        let (x, pdf_u, _) = sample_segments(func, cdf, self.marginal.func()[j], u.x);
        (Vec2::new(x, v), pdf_u * pdf_v)
    }

    /// [`Distribution2D::sample_continuous`] of each of `u` into `out` (as long), bit for
    /// bit, one step at a time across all of them: the draws are independent, so the loads
    /// of each step from the large row tables overlap instead of waiting one after another.
    pub fn sample_continuous_each(&self, u: &[Vec2], out: &mut [(Vec2, f32)]) {
        assert_eq!(u.len(), out.len(), "one answer per draw");
        const CHUNK: usize = 16;
        for (u, out) in u.chunks(CHUNK).zip(out.chunks_mut(CHUNK)) {
            let mut row = [(0.0f32, 0.0f32, 0usize); CHUNK];
            let mut ux = [0.0f32; CHUNK];
            let mut found = [0usize; CHUNK];
            // Each step asks for the lines that the next one reads.
            let coarse_lines = (self.coarse_len() * 4).div_ceil(64) + 1;
            for k in 0..u.len() {
                row[k] = self.marginal.sample_continuous(u[k].y);
                ux[k] = unit(u[k].x);
                let (_, (_, coarse)) = self.row(row[k].2);
                crate::simd::prefetch(&coarse[0], coarse_lines);
            }
            for k in 0..u.len() {
                let (func, (cdf, coarse)) = self.row(row[k].2);
                found[k] = coarse_entries_at_or_below(coarse, ux[k]);
                let lo = ((found[k] - 1) * COARSE_STRIDE).min(func.len() - 1);
                crate::simd::prefetch(&cdf[lo], 3);
                crate::simd::prefetch(&func[lo], 3);
            }
            for k in 0..u.len() {
                let (_, (cdf, _)) = self.row(row[k].2);
                found[k] = entries_at_or_below_from(cdf, found[k], ux[k]);
            }
            for k in 0..u.len() {
                let (v, pdf_v, j) = row[k];
                let (func, (cdf, _)) = self.row(j);
                let integral = self.marginal.func()[j];
                let (x, pdf_u, _) = segment_point(func, cdf, integral, ux[k], found[k]);
                out[k] = (Vec2::new(x, v), pdf_u * pdf_v);
            }
        }
    }

    /// The density at `p` (the nearest edge's for points outside [0, 1)^2).
    #[inline]
    pub fn pdf(&self, p: Vec2) -> f32 {
        let j = segment_of(p.y, self.nv());
        let (func, _) = self.row(j);
        let row_integral = self.marginal.func()[j];
        segment_pdf(func, row_integral, segment_of(p.x, self.nu)) * self.marginal.pdf(p.y)
    }

    /// Asks the caches for the cell that [`Distribution2D::pdf`] reads at `p`.
    #[inline]
    pub fn prefetch(&self, p: Vec2) {
        let (j, i) = (segment_of(p.y, self.nv()), segment_of(p.x, self.nu));
        crate::simd::prefetch(&self.func[j * self.nu + i], 1);
    }

    /// Bytes held on the heap.
    pub fn memory_bytes(&self) -> usize {
        (self.func.capacity() + self.row_cdf.capacity() + self.row_coarse.capacity())
            * std::mem::size_of::<f32>()
            + self.marginal.memory_bytes()
    }
}

#[cfg(test)]
mod tests;
