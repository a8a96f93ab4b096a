//! The AOVs' per-pixel sums, for a tile's pass or for the whole image, kept beside the
//! beauty's and added in the same order (so they are as deterministic as the beauty): f64
//! sums of the filtered features, the filter weights of the samples that hit something
//! (depth and position are means over those), the squares of the beauty's samples (for the
//! variance), and the ids of each pixel's first sample.

use super::features::Features;
use super::{Aov, AovSet};
use crate::math::Vec3;
use crate::render::Tile;

/// Where each feature sits among a pixel's f64 values (`None`: not kept).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Layout {
    albedo: Option<usize>,
    normal: Option<usize>,
    depth: Option<usize>,
    position: Option<usize>,
    /// The filter weights of the samples that hit something (for depth and position).
    hit_weight: Option<usize>,
    /// The squares of the beauty's weighted samples (for the variance).
    squares: Option<usize>,
    /// Values per pixel.
    stride: usize,
}

impl Layout {
    fn new(set: AovSet) -> Layout {
        let mut l = Layout::default();
        let mut take = |n: usize| {
            let at = l.stride;
            l.stride += n;
            Some(at)
        };
        let want = |a: Aov| set.contains(a);
        l.albedo = want(Aov::Albedo).then(|| take(3)).flatten();
        l.normal = want(Aov::Normal).then(|| take(3)).flatten();
        l.depth = want(Aov::Depth).then(|| take(1)).flatten();
        l.position = want(Aov::Position).then(|| take(3)).flatten();
        let hits = want(Aov::Depth) || want(Aov::Position);
        l.hit_weight = hits.then(|| take(1)).flatten();
        l.squares = want(Aov::Variance).then(|| take(3)).flatten();
        l
    }
}

/// The ids of a pixel whose first sample hit nothing (or that has no sample yet).
pub const NO_ID: [u32; 3] = [u32::MAX; 3];

/// One pixel's sums over its samples as another renderer (the GPU backend) computes them: the
/// features weighted by the samples' filter weights, as [`AovSums::add_sample`] sums them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelSums {
    /// Albedo.
    pub albedo: [f64; 3],
    /// Shading normal.
    pub normal: [f64; 3],
    /// Depth of the samples that hit something.
    pub depth: f64,
    /// Position of the samples that hit something.
    pub position: [f64; 3],
    /// The filter weights of the samples that hit something.
    pub hit_weight: f64,
    /// The squares of the beauty's weighted samples.
    pub squares: [f64; 3],
    /// Object, material and primitive of the pixel's first sample ([`NO_ID`] for a miss).
    pub ids: [u32; 3],
}

/// Per-pixel sums of the AOVs of a set, row-major over a tile or an image.
#[derive(Clone, Debug, PartialEq)]
pub struct AovSums {
    set: AovSet,
    layout: Layout,
    /// `stride` f64 values per pixel.
    values: Vec<f64>,
    /// Object, material and primitive of each pixel's first sample (empty without id AOVs).
    ids: Vec<[u32; 3]>,
    /// Whether these sums hold each pixel's first sample (sample 0), whose ids they carry.
    has_first: bool,
}

impl AovSums {
    /// Zero sums of `set` for `pixels` pixels; `has_first` when they will hold sample 0.
    pub fn new(set: AovSet, pixels: usize, has_first: bool) -> AovSums {
        let layout = Layout::new(set);
        AovSums {
            set,
            layout,
            values: vec![0.0; layout.stride * pixels],
            ids: if set.has_ids() {
                vec![NO_ID; pixels]
            } else {
                Vec::new()
            },
            has_first,
        }
    }

    /// The AOVs summed.
    pub fn set(&self) -> AovSet {
        self.set
    }

    /// Whether a sample's features are needed (the set holds more than samples and variance).
    pub fn wants_features(&self) -> bool {
        self.layout.albedo.is_some()
            || self.layout.normal.is_some()
            || self.layout.hit_weight.is_some()
            || !self.ids.is_empty()
    }

    /// Whether the beauty's squares are summed ([`AovSums::add_square`]).
    pub fn wants_squares(&self) -> bool {
        self.layout.squares.is_some()
    }

    /// Adds sample features `f` of filter weight `weight` to pixel `pixel`; `first` for the
    /// pixel's sample 0, whose ids are kept.
    #[inline]
    pub fn add_sample(&mut self, pixel: usize, f: &Features, weight: f32, first: bool) {
        let l = self.layout;
        let v = &mut self.values[pixel * l.stride..(pixel + 1) * l.stride];
        let w = weight as f64;
        let add = |v: &mut [f64], at: Option<usize>, x: Vec3| {
            if let Some(i) = at {
                for (s, c) in v[i..i + 3].iter_mut().zip(x.to_array()) {
                    *s += c as f64 * w;
                }
            }
        };
        add(v, l.albedo, f.albedo);
        add(v, l.normal, f.normal);
        if let Some(hit) = &f.first {
            if let Some(i) = l.depth {
                v[i] += hit.depth as f64 * w;
            }
            add(v, l.position, hit.position);
            if let Some(i) = l.hit_weight {
                v[i] += w;
            }
        }
        if first && !self.ids.is_empty() {
            self.ids[pixel] = f.first.map_or(NO_ID, |h| h.ids);
        }
    }

    /// Adds the sums `s` of pixel `pixel`'s samples, which include its first (what the set
    /// keeps of them).
    pub fn add_pixel_sums(&mut self, pixel: usize, s: &PixelSums) {
        let l = self.layout;
        let v = &mut self.values[pixel * l.stride..(pixel + 1) * l.stride];
        let mut add = |at: Option<usize>, x: &[f64]| {
            if let Some(i) = at {
                for (a, b) in v[i..i + x.len()].iter_mut().zip(x) {
                    *a += b;
                }
            }
        };
        add(l.albedo, &s.albedo);
        add(l.normal, &s.normal);
        add(l.depth, &[s.depth]);
        add(l.position, &s.position);
        add(l.hit_weight, &[s.hit_weight]);
        add(l.squares, &s.squares);
        if !self.ids.is_empty() {
            self.ids[pixel] = s.ids;
        }
        self.has_first = true;
    }

    /// Adds the square of a weighted beauty sample `x` to pixel `pixel` (variance only).
    #[inline]
    pub fn add_square(&mut self, pixel: usize, x: Vec3) {
        if let Some(i) = self.layout.squares {
            let v = &mut self.values[pixel * self.layout.stride + i..][..3];
            for (s, c) in v.iter_mut().zip(x.to_array()) {
                *s += c as f64 * c as f64;
            }
        }
    }

    /// Adds the sums `t` of `tile` (its pixels row-major) into these, an image `width` wide;
    /// the tile's ids are taken where it holds the first samples.
    pub fn add_tile(&mut self, width: u32, tile: Tile, t: &AovSums) {
        debug_assert_eq!(self.set, t.set);
        let tw = (tile.x1 - tile.x0) as usize;
        let stride = self.layout.stride;
        for row in 0..(tile.y1 - tile.y0) as usize {
            let dst = (tile.y0 as usize + row) * width as usize + tile.x0 as usize;
            let src = row * tw;
            let (d, s) = (
                &mut self.values[dst * stride..(dst + tw) * stride],
                &t.values[src * stride..(src + tw) * stride],
            );
            for (a, b) in d.iter_mut().zip(s) {
                *a += b;
            }
            if t.has_first && !self.ids.is_empty() {
                self.ids[dst..dst + tw].copy_from_slice(&t.ids[src..src + tw]);
            }
        }
        self.has_first |= t.has_first;
    }

    /// The f64 values, `stride` per pixel (for checkpoints).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The ids per pixel (empty without id AOVs; for checkpoints).
    pub fn ids(&self) -> &[[u32; 3]] {
        &self.ids
    }

    /// Sums of `set` for `pixels` pixels from their stored `values` and `ids` (a checkpoint's,
    /// or a distributed task's; `has_first` as for [`AovSums::new`]), `None` when their
    /// lengths do not fit the set.
    pub fn from_parts(
        set: AovSet,
        pixels: usize,
        values: Vec<f64>,
        ids: Vec<[u32; 3]>,
        has_first: bool,
    ) -> Option<AovSums> {
        let mut s = AovSums::new(set, pixels, has_first);
        if values.len() != s.values.len() || ids.len() != s.ids.len() {
            return None;
        }
        (s.values, s.ids) = (values, ids);
        Some(s)
    }

    /// f64 values per pixel of `set` (for sizes and checkpoints).
    pub fn values_per_pixel(set: AovSet) -> usize {
        Layout::new(set).stride
    }

    /// The value of `aov` at `pixel` after `samples` samples, the beauty's sums there being
    /// `beauty`: `out` receives its channels (3 for colours and vectors, 1 otherwise; ids and
    /// samples are [`AovSums::id`] and the caller's).
    pub fn resolve(&self, aov: Aov, pixel: usize, samples: u32, beauty: [f64; 3], out: &mut [f32]) {
        let l = self.layout;
        let v = &self.values[pixel * l.stride..(pixel + 1) * l.stride];
        let n = samples.max(1) as f64;
        let mean3 = |at: Option<usize>, by: f64, out: &mut [f32]| {
            let i = at.expect("the set holds it");
            for (o, s) in out.iter_mut().zip(&v[i..i + 3]) {
                *o = (s / by) as f32;
            }
        };
        let hits = l.hit_weight.map_or(0.0, |i| v[i]);
        match aov {
            Aov::Albedo => mean3(l.albedo, n, out),
            Aov::Normal => mean3(l.normal, n, out),
            Aov::Depth => {
                out[0] = match hits > 0.0 {
                    true => (v[l.depth.expect("the set holds it")] / hits) as f32,
                    false => f32::INFINITY,
                }
            }
            Aov::Position => match hits > 0.0 {
                true => mean3(l.position, hits, out),
                false => out[..3].fill(0.0),
            },
            Aov::Variance => {
                let i = l.squares.expect("the set holds it");
                for c in 0..3 {
                    out[c] = variance_of_mean(beauty[c], v[i + c], samples) as f32;
                }
            }
            Aov::Object | Aov::Material | Aov::Primitive | Aov::Samples => {
                unreachable!("integer AOVs are not resolved as floats")
            }
        }
    }

    /// The id `aov` (object, material or primitive) of `pixel`'s first sample.
    pub fn id(&self, aov: Aov, pixel: usize) -> u32 {
        let k = match aov {
            Aov::Object => 0,
            Aov::Material => 1,
            Aov::Primitive => 2,
            _ => unreachable!("not an id"),
        };
        self.ids[pixel][k]
    }
}

/// The variance of the mean of `n` samples whose sum is `sum` and sum of squares `squares`:
/// `(squares - sum^2 / n) / (n (n - 1))`, 0 for fewer than two samples (and never negative,
/// which rounding could otherwise make it).
pub fn variance_of_mean(sum: f64, squares: f64, n: u32) -> f64 {
    if n < 2 {
        return 0.0;
    }
    let n = n as f64;
    ((squares - sum * sum / n) / (n * (n - 1.0))).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variance_of_the_mean_matches_the_textbook_formula() {
        let xs = [1.0, 2.0, 4.0, 7.0];
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let s2 = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
        let got = variance_of_mean(xs.iter().sum(), xs.iter().map(|x| x * x).sum(), 4);
        assert!((got - s2 / n).abs() < 1e-12, "{got} vs {}", s2 / n);
        assert_eq!(variance_of_mean(3.0, 9.0, 1), 0.0);
    }

    #[test]
    fn tiles_add_into_their_place_and_ids_come_from_the_first_pass() {
        let set = AovSet::of(&[Aov::Depth, Aov::Object]);
        let mut image = AovSums::new(set, 4 * 2, false);
        let tile = Tile {
            x0: 2,
            y0: 1,
            x1: 4,
            y1: 2,
        };
        let hit = |depth, object| Features {
            albedo: Vec3::ZERO,
            normal: Vec3::ZERO,
            first: Some(super::super::features::FirstHit {
                depth,
                position: Vec3::ZERO,
                ids: [object, 0, 0],
            }),
        };
        let mut first = AovSums::new(set, 2, true);
        first.add_sample(1, &hit(2.0, 5), 1.0, true);
        let mut later = AovSums::new(set, 2, false);
        later.add_sample(1, &hit(4.0, 9), 1.0, true);
        image.add_tile(4, tile, &first);
        image.add_tile(4, tile, &later);
        let mut d = [0.0f32];
        image.resolve(Aov::Depth, 7, 2, [0.0; 3], &mut d);
        assert_eq!(d[0], 3.0, "the mean over the samples that hit");
        image.resolve(Aov::Depth, 6, 2, [0.0; 3], &mut d);
        assert_eq!(d[0], f32::INFINITY, "no sample hit");
        assert_eq!(image.id(Aov::Object, 7), 5, "the first sample's id");
        assert_eq!(image.id(Aov::Object, 6), u32::MAX);
    }
}
