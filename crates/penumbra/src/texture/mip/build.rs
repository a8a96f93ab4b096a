//! Building the MIP pyramid: each level half the last (floor, at least 1) down to 1x1,
//! filtered in linear space.
//!
//! Each level is a box filter of the one above it over each new texel's exact footprint:
//! along an axis of `n` texels shrunk to `m`, new texel `i` covers [i n / m, (i + 1) n / m)
//! of the old texels and averages them weighted by how much of each it covers. For even `n`
//! that is the usual 2x2 average; for odd `n` the footprint is 2 + 1/m texels wide and the
//! texels it cuts count in part on both sides, so every old texel's full weight goes into the
//! new level and the mean is kept exactly (a plain 2x2 average would drop the last row or
//! column). The weights are exact rationals (integer overlaps over `n`).
//!
//! Each level is computed from the previous level's f32 values, before they are rounded to
//! the stored precision, so the rounding does not accumulate down the pyramid: every level's
//! mean is within rounding of level 0's. Colour and alpha are averaged separately (not
//! premultiplied), which keeps every channel's mean.

use super::Level;
use crate::texture::texel::{is_alpha, Code};
use crate::texture::ColorSpace;

/// The old texels that one new texel averages along an axis, and their weights (at most
/// four: a footprint is at most three texels wide, starting anywhere).
#[derive(Clone, Copy, Debug)]
struct Taps {
    first: usize,
    count: usize,
    weights: [f32; 4],
}

/// The size of the level below one of `n` texels along an axis.
pub(super) fn halve(n: u32) -> u32 {
    (n / 2).max(1)
}

/// The taps of each new texel when `n` old texels become `m`.
fn box_taps(n: u32, m: u32) -> Vec<Taps> {
    let (n, m) = (u64::from(n), u64::from(m));
    (0..m)
        .map(|i| {
            // In units of 1/m of an old texel: the footprint is [i n, (i + 1) n), old texel
            // j is [j m, (j + 1) m).
            let (lo, hi) = (i * n, (i + 1) * n);
            let first = lo / m;
            let end = hi.div_ceil(m).min(n);
            let mut weights = [0.0f32; 4];
            for (k, j) in (first..end).enumerate() {
                let overlap = hi.min((j + 1) * m) - lo.max(j * m);
                weights[k] = (overlap as f64 / n as f64) as f32;
            }
            Taps {
                first: first as usize,
                count: (end - first) as usize,
                weights,
            }
        })
        .collect()
}

/// The next level of a `width` x `height` level of `channels` values per texel, whose row
/// `y` `row(y, buffer)` writes as linear values: `halve(width) * halve(height) * channels`
/// values.
///
/// Output row by output row: the (at most four) source rows it covers are read and filtered
/// along x, then summed with their weights, so nothing larger than the output is held.
fn downsample(
    width: u32,
    height: u32,
    channels: usize,
    mut row: impl FnMut(usize, &mut [f32]),
) -> Vec<f32> {
    let (new_width, new_height) = (halve(width), halve(height));
    let (x_taps, y_taps) = (box_taps(width, new_width), box_taps(height, new_height));
    let out_len = new_width as usize * channels;
    let mut source = vec![0.0f32; width as usize * channels];
    let mut filtered = vec![0.0f32; out_len];
    let mut out = vec![0.0f32; new_height as usize * out_len];
    for (y_tap, out_row) in y_taps.iter().zip(out.chunks_exact_mut(out_len)) {
        for (k, &y_weight) in y_tap.weights[..y_tap.count].iter().enumerate() {
            row(y_tap.first + k, &mut source);
            filtered.fill(0.0);
            for (x_tap, texel) in x_taps.iter().zip(filtered.chunks_exact_mut(channels)) {
                for (j, &x_weight) in x_tap.weights[..x_tap.count].iter().enumerate() {
                    let start = (x_tap.first + j) * channels;
                    for (value, &s) in texel.iter_mut().zip(&source[start..start + channels]) {
                        *value += x_weight * s;
                    }
                }
            }
            for (value, &f) in out_row.iter_mut().zip(&filtered) {
                *value += y_weight * f;
            }
        }
    }
    out
}

/// The pyramid whose level 0 is `texels` (`width` x `height` texels of `channels` codes):
/// every level down to 1x1.
pub(super) fn levels<T: Code>(
    width: u32,
    height: u32,
    channels: usize,
    texels: Box<[T]>,
    space: ColorSpace,
) -> Vec<Level<T>> {
    let decode = T::decode(space);
    let mut levels = vec![Level::new(width, height, texels)];
    // The last level's linear values, unrounded (a quarter of level 0's texels at most);
    // level 0's are decoded row by row instead, so the full image never exists in f32.
    let mut linear: Option<Vec<f32>> = None;
    let (mut w, mut h) = (width, height);
    while w > 1 || h > 1 {
        let row_len = w as usize * channels;
        let values = match &linear {
            Some(values) => downsample(w, h, channels, |y, row| {
                row.copy_from_slice(&values[y * row_len..(y + 1) * row_len]);
            }),
            None => {
                let codes = &levels[0].texels;
                downsample(w, h, channels, |y, row| {
                    let source = &codes[y * row_len..(y + 1) * row_len];
                    for (i, (value, &code)) in row.iter_mut().zip(source).enumerate() {
                        *value = decode.channel(code, channels, i % channels);
                    }
                })
            }
        };
        let (nw, nh) = (halve(w), halve(h));
        let codes: Box<[T]> = values
            .iter()
            .enumerate()
            .map(|(i, &v)| T::encode(v, space, is_alpha(channels, i % channels)))
            .collect();
        levels.push(Level::new(nw, nh, codes));
        linear = Some(values);
        (w, h) = (nw, nh);
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_taps_cover_every_old_texel_once() {
        for n in 1..40u32 {
            let m = halve(n);
            let taps = box_taps(n, m);
            let mut weight_of = vec![0.0f64; n as usize];
            for t in &taps {
                assert!(t.count <= 4 && t.count >= 1, "n {n}");
                let sum: f64 = t.weights[..t.count].iter().map(|&w| w as f64).sum();
                // Each new texel averages: its weights sum to one.
                assert!((sum - 1.0).abs() < 1e-6, "n {n}: weights sum to {sum}");
                for k in 0..t.count {
                    weight_of[t.first + k] += t.weights[k] as f64 * n as f64 / m as f64;
                }
            }
            // Each old texel contributes its whole weight, split among the new ones.
            for (j, w) in weight_of.iter().enumerate() {
                assert!((w - 1.0).abs() < 1e-5, "n {n}: old texel {j} weighs {w}");
            }
        }
    }

    #[test]
    fn even_sizes_average_pairs_and_odd_sizes_split_the_middle_texel() {
        let t = box_taps(4, 2);
        assert_eq!((t[1].first, t[1].count), (2, 2));
        assert_eq!(&t[1].weights[..2], &[0.5, 0.5]);
        // Three texels into one: a third each.
        let t = box_taps(3, 1);
        assert_eq!((t[0].first, t[0].count), (0, 3));
        for w in &t[0].weights[..3] {
            assert!((w - 1.0 / 3.0).abs() < 1e-7);
        }
        // Five into two: [0, 2.5) and [2.5, 5), texel 2 split in halves.
        let t = box_taps(5, 2);
        assert_eq!(
            (t[0].first, t[0].count, t[1].first, t[1].count),
            (0, 3, 2, 3)
        );
        assert_eq!(&t[0].weights[..3], &[0.4, 0.4, 0.2]);
        assert_eq!(&t[1].weights[..3], &[0.2, 0.4, 0.4]);
    }

    #[test]
    fn sizes_halve_down_to_one() {
        assert_eq!(
            [1, 2, 3, 4, 5, 1023].map(halve),
            [1, 1, 1, 2, 2, 511],
            "floor, at least 1"
        );
    }
}
