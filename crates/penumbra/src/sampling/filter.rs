//! Pixel reconstruction filters, applied by filter importance sampling: each camera sample
//! is placed around its pixel's centre with a density that follows the filter, and carries
//! the weight `f / (p * integral of f)` (1 for box, tent and nearly 1 for the Gaussian;
//! negative in Mitchell's lobes). A sample thus belongs to one pixel only: tiles stay
//! independent and the image does not depend on how the work is split (pbrt-v4 8.8).

use crate::math::lanes::{F32s, F32S_LANES};
use crate::math::Vec2;

/// The filter of the `filter` command; all are separable, `f(x, y) = f(x) f(y)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PixelFilter {
    /// Constant over `[-radius, radius]^2`.
    Box {
        /// Half-width in pixels (0.5: the pixel's own square).
        radius: f32,
    },
    /// `max(0, radius - |x|)`.
    Tent {
        /// Half-width in pixels.
        radius: f32,
    },
    /// `max(0, g(x) - g(radius))` with g a Gaussian of standard deviation `sigma`.
    Gaussian {
        /// Half-width in pixels.
        radius: f32,
        /// Standard deviation in pixels.
        sigma: f32,
    },
    /// Mitchell and Netravali's cubic with parameters B and C, over `[-radius, radius]`.
    Mitchell {
        /// Half-width in pixels.
        radius: f32,
        /// The B parameter.
        b: f32,
        /// The C parameter.
        c: f32,
    },
}

impl Default for PixelFilter {
    fn default() -> Self {
        PixelFilter::Box { radius: 0.5 }
    }
}

impl PixelFilter {
    /// The filter names of the `filter` command.
    pub const NAMES: [&'static str; 4] = ["box", "tent", "gaussian", "mitchell"];

    /// The named filter with its default parameters (pbrt-v4's): box 0.5, tent 1,
    /// Gaussian radius 1.5 and sigma 0.5, Mitchell radius 2 with B = C = 1/3.
    pub fn named(index: usize) -> PixelFilter {
        match index {
            0 => PixelFilter::Box { radius: 0.5 },
            1 => PixelFilter::Tent { radius: 1.0 },
            2 => PixelFilter::Gaussian {
                radius: 1.5,
                sigma: 0.5,
            },
            _ => PixelFilter::Mitchell {
                radius: 2.0,
                b: 1.0 / 3.0,
                c: 1.0 / 3.0,
            },
        }
    }

    /// The name used in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            PixelFilter::Box { .. } => Self::NAMES[0],
            PixelFilter::Tent { .. } => Self::NAMES[1],
            PixelFilter::Gaussian { .. } => Self::NAMES[2],
            PixelFilter::Mitchell { .. } => Self::NAMES[3],
        }
    }

    /// The same filter with another radius.
    pub fn with_radius(self, r: f32) -> PixelFilter {
        match self {
            PixelFilter::Box { .. } => PixelFilter::Box { radius: r },
            PixelFilter::Tent { .. } => PixelFilter::Tent { radius: r },
            PixelFilter::Gaussian { sigma, .. } => PixelFilter::Gaussian { radius: r, sigma },
            PixelFilter::Mitchell { b, c, .. } => PixelFilter::Mitchell { radius: r, b, c },
        }
    }

    /// Half-width in pixels.
    pub fn radius(&self) -> f32 {
        match *self {
            PixelFilter::Box { radius }
            | PixelFilter::Tent { radius }
            | PixelFilter::Gaussian { radius, .. }
            | PixelFilter::Mitchell { radius, .. } => radius,
        }
    }

    /// The 1D filter function.
    pub fn eval_1d(&self, x: f32) -> f32 {
        let x = x.abs();
        match *self {
            PixelFilter::Box { radius } => (x <= radius) as u32 as f32,
            PixelFilter::Tent { radius } => (radius - x).max(0.0),
            PixelFilter::Gaussian { radius, sigma } => {
                let g = |x: f32| (-x * x / (2.0 * sigma * sigma)).exp();
                if x > radius {
                    0.0
                } else {
                    (g(x) - g(radius)).max(0.0)
                }
            }
            PixelFilter::Mitchell { radius, b, c } => {
                // The cubic is defined on [-2, 2]; scale it to the radius.
                let x = 2.0 * x / radius;
                if x < 1.0 {
                    ((12.0 - 9.0 * b - 6.0 * c) * x * x * x
                        + (-18.0 + 12.0 * b + 6.0 * c) * x * x
                        + (6.0 - 2.0 * b))
                        / 6.0
                } else if x < 2.0 {
                    ((-b - 6.0 * c) * x * x * x
                        + (6.0 * b + 30.0 * c) * x * x
                        + (-12.0 * b - 48.0 * c) * x
                        + (8.0 * b + 24.0 * c))
                        / 6.0
                } else {
                    0.0
                }
            }
        }
    }
}

/// Bins of a tabulated filter's sampling distribution over `[-radius, radius]`.
const BINS: usize = 128;
/// Quadrature points per bin for the table and the filter's integral.
const SUBSAMPLES: usize = 16;

/// Draws sample offsets for a filter: analytic for box and tent, a tabulated distribution of
/// `|f|` for the Gaussian and Mitchell filters.
#[derive(Clone, Debug, PartialEq)]
pub struct FilterSampler {
    filter: PixelFilter,
    /// Cumulative |f| over the bins, normalised to end at 1 (tabulated filters only).
    cdf: Vec<f32>,
    /// The integral of f over [-radius, radius] (tabulated filters only).
    integral: f32,
}

impl FilterSampler {
    /// Prepares sampling of `filter` (the radius must be positive).
    pub fn new(filter: PixelFilter) -> Self {
        let mut cdf = Vec::new();
        let mut integral = 1.0;
        if matches!(
            filter,
            PixelFilter::Gaussian { .. } | PixelFilter::Mitchell { .. }
        ) {
            let r = filter.radius() as f64;
            let h = 2.0 * r / (BINS * SUBSAMPLES) as f64;
            let (mut abs, mut signed) = (0.0f64, 0.0f64);
            cdf.reserve(BINS);
            for bin in 0..BINS {
                for k in 0..SUBSAMPLES {
                    let x = -r + ((bin * SUBSAMPLES + k) as f64 + 0.5) * h;
                    let f = filter.eval_1d(x as f32) as f64 * h;
                    abs += f.abs();
                    signed += f;
                }
                cdf.push(abs);
            }
            cdf.iter_mut().for_each(|c| *c /= abs);
            integral = signed as f32;
            return FilterSampler {
                filter,
                cdf: cdf.into_iter().map(|c| c as f32).collect(),
                integral,
            };
        }
        FilterSampler {
            filter,
            cdf: Vec::new(),
            integral,
        }
    }

    /// The filter.
    pub fn filter(&self) -> PixelFilter {
        self.filter
    }

    /// A tabulated filter's (Gaussian, Mitchell) cumulative distribution of |f| over
    /// [`Self::TABLE_BINS`] equal bins of [-radius, radius], and the integral of f; `None`
    /// for the box and the tent. The GPU backend samples from the same table.
    pub fn table(&self) -> Option<(&[f32], f32)> {
        (!self.cdf.is_empty()).then_some((&self.cdf[..], self.integral))
    }

    /// The bins of [`Self::table`].
    pub const TABLE_BINS: usize = BINS;

    /// Offset from the pixel centre (pixels) and weight for a uniform point `u` in [0, 1)^2.
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (x, wx) = self.sample_1d(u.x);
        let (y, wy) = self.sample_1d(u.y);
        (Vec2::new(x, y), wx * wy)
    }

    /// [`FilterSampler::sample`] of sixteen points at once (`u`: their coordinates), bit
    /// for bit: the box and the tent in lane arithmetic, the tabulated filters lane by lane.
    #[inline(always)]
    pub fn sample_lanes(&self, u: [F32s; 2]) -> ([F32s; 2], F32s) {
        let one = F32s::splat(1.0);
        match self.filter {
            PixelFilter::Box { radius } => (u.map(|u| (2.0 * u - 1.0) * radius), one),
            PixelFilter::Tent { radius } => {
                let tent = |u: F32s| {
                    let below = (2.0 * u).sqrt() - 1.0;
                    let above = 1.0 - (2.0 - 2.0 * u).sqrt();
                    u.lt(F32s::splat(0.5)).select(below, above) * radius
                };
                (u.map(tent), one)
            }
            _ => {
                let mut offset = [F32s::splat(0.0); 2];
                let mut weight = F32s::splat(0.0);
                for k in 0..F32S_LANES {
                    let (o, w) = self.sample(Vec2::new(u[0].0[k], u[1].0[k]));
                    (offset[0].0[k], offset[1].0[k], weight.0[k]) = (o.x, o.y, w);
                }
                (offset, weight)
            }
        }
    }

    /// One axis of [`FilterSampler::sample`]: inline for the box and the tent (one per
    /// camera sample, in the tile loop), the tabulated filters out of line.
    #[inline]
    fn sample_1d(&self, u: f32) -> (f32, f32) {
        match self.filter {
            PixelFilter::Box { radius } => ((2.0 * u - 1.0) * radius, 1.0),
            PixelFilter::Tent { radius } => {
                let x = if u < 0.5 {
                    (2.0 * u).sqrt() - 1.0
                } else {
                    1.0 - (2.0 - 2.0 * u).sqrt()
                };
                (x * radius, 1.0)
            }
            _ => self.sample_tabulated(u),
        }
    }

    /// [`FilterSampler::sample_1d`] of a tabulated filter (Gaussian, Mitchell).
    #[inline(never)]
    fn sample_tabulated(&self, u: f32) -> (f32, f32) {
        let r = self.filter.radius();
        let bin = self.cdf.partition_point(|&c| c <= u).min(BINS - 1);
        let lo = if bin == 0 { 0.0 } else { self.cdf[bin - 1] };
        let mass = self.cdf[bin] - lo;
        let within = if mass > 0.0 { (u - lo) / mass } else { 0.5 };
        let width = 2.0 * r / BINS as f32;
        let x = -r + (bin as f32 + within.clamp(0.0, 1.0)) * width;
        // Density of x: the bin's share of |f|, spread evenly over the bin.
        let pdf = mass / width;
        if pdf <= 0.0 {
            return (x, 0.0);
        }
        (x, self.filter.eval_1d(x) / (pdf * self.integral))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Monte Carlo estimate, with the filter's own samples, of the normalised filtered value
    /// of `g` at the origin, against quadrature of `f g / integral f`.
    fn check(filter: PixelFilter, g: impl Fn(f32) -> f32) {
        let s = FilterSampler::new(filter);
        let n = 200_000;
        let mut est = 0.0f64;
        for i in 0..n {
            let u = (i as f32 + 0.5) / n as f32;
            let (x, w) = s.sample_1d(u);
            assert!(x.abs() <= filter.radius() + 1e-5, "{filter:?}: {x}");
            est += (w * g(x)) as f64;
        }
        est /= n as f64;
        let r = filter.radius() as f64;
        let m = 100_000;
        let h = 2.0 * r / m as f64;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..m {
            let x = (-r + (i as f64 + 0.5) * h) as f32;
            num += (filter.eval_1d(x) * g(x)) as f64 * h;
            den += filter.eval_1d(x) as f64 * h;
        }
        let want = num / den;
        assert!(
            (est - want).abs() < 2e-3 * want.abs().max(1.0),
            "{filter:?}: {est} vs {want}"
        );
    }

    #[test]
    fn filtered_values_match_quadrature() {
        for (i, _) in PixelFilter::NAMES.iter().enumerate() {
            let f = PixelFilter::named(i);
            check(f, |_| 1.0);
            check(f, |x| 1.0 + x + 0.5 * x * x);
            check(f, |x| (3.0 * x).cos() + 2.0);
            check(f.with_radius(0.8), |x| (x > 0.1) as u32 as f32);
        }
    }

    #[test]
    fn the_centre_maps_to_the_centre_and_mitchell_has_negative_lobes() {
        for i in 0..4 {
            let (o, _) = FilterSampler::new(PixelFilter::named(i)).sample(Vec2::splat(0.5));
            assert!(o.length() < 0.02, "{i}: {o}");
        }
        let m = PixelFilter::named(3);
        assert!(m.eval_1d(1.5) < 0.0 && m.eval_1d(0.0) > 0.0);
        let s = FilterSampler::new(m);
        let negative = (0..1000)
            .map(|i| s.sample_1d((i as f32 + 0.5) / 1000.0).1)
            .filter(|w| *w < 0.0)
            .count();
        assert!(negative > 0);
    }
}
