//! Wrap modes: where a texture coordinate outside [0, 1] reads.

use super::UnknownName;
use crate::math::floor;
use std::fmt;
use std::str::FromStr;

/// How coordinates outside [0, 1] (and texel indices outside the image) map into it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// Tiles the image: period 1 in uv.
    Repeat,
    /// Tiles the image and its mirror image alternately: period 2 in uv, as OpenGL's
    /// `MIRRORED_REPEAT` (glTF sampler wrap 33648).
    Mirror,
    /// Repeats the edge texels outward (OpenGL's `CLAMP_TO_EDGE`).
    Clamp,
}

impl Wrap {
    /// The name the scene formats use: `repeat`, `mirror` or `clamp`.
    pub fn name(self) -> &'static str {
        match self {
            Wrap::Repeat => "repeat",
            Wrap::Mirror => "mirror",
            Wrap::Clamp => "clamp",
        }
    }

    /// The index in [0, n) that texel index `i` of a row or column of `n` texels reads.
    pub fn index(self, i: i64, n: u32) -> usize {
        let n = i64::from(n.max(1));
        let wrapped = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m >= n {
                    2 * n - 1 - m
                } else {
                    m
                }
            }
            Wrap::Clamp => i.clamp(0, n - 1),
        };
        wrapped as usize
    }

    /// The two texels that linear filtering at `coord` blends along an axis of `n` texels
    /// (`n_f` is `n` as f32, given so that the lookup converts nothing), and the weight of
    /// the second.
    ///
    /// `coord` is in [0, 1] across the image; texel `i` covers [i / n, (i + 1) / n) and its
    /// centre is at (i + 0.5) / n. Repeat and mirror fold the coordinate into one period
    /// first (in uv units, where the f32 spacing is finest), with a floor and no division;
    /// the mirror's reflection at the image's edge then reads the edge texel twice, exactly
    /// as [`Wrap::index`] of the unfolded coordinate would. Never out of range, whatever
    /// `coord` is (NaN reads texel 0 with a NaN weight).
    #[inline]
    pub(crate) fn linear_taps(self, coord: f32, n: u32, n_f: f32) -> (usize, usize, f32) {
        let last = n as i32 - 1;
        let folded = match self {
            Wrap::Repeat => coord - floor(coord),
            Wrap::Mirror => {
                let m = coord - 2.0 * floor(coord * 0.5);
                if m > 1.0 {
                    2.0 - m
                } else {
                    m
                }
            }
            // Beyond a texel past either edge both taps are the edge texel: clamping there
            // keeps the index in i32 whatever the coordinate.
            Wrap::Clamp => coord.clamp(-1.0, 2.0),
        };
        let s = folded * n_f - 0.5;
        let below = floor(s);
        let weight = s - below;
        let i = below as i32;
        let (i0, i1) = match self {
            // The folded coordinate is in [0, 1], so i is in [-1, n - 1].
            Wrap::Repeat => (
                if i < 0 { last } else { i.min(last) },
                if i >= last { 0 } else { (i + 1).max(0) },
            ),
            Wrap::Mirror | Wrap::Clamp => (i.clamp(0, last), (i + 1).clamp(0, last)),
        };
        (i0 as usize, i1 as usize, weight)
    }
}

/// The wrap modes of a texture's two axes: along u (across the image) and along v (up it),
/// glTF's `wrapS` and `wrapT`. One mode converts into both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Wraps {
    /// Along u.
    pub u: Wrap,
    /// Along v.
    pub v: Wrap,
}

impl From<Wrap> for Wraps {
    fn from(w: Wrap) -> Wraps {
        Wraps { u: w, v: w }
    }
}

impl fmt::Display for Wrap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Wrap {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, UnknownName> {
        match s {
            "repeat" => Ok(Wrap::Repeat),
            "mirror" => Ok(Wrap::Mirror),
            "clamp" => Ok(Wrap::Clamp),
            _ => Err(UnknownName {
                what: "wrap mode",
                name: s.to_string(),
                expected: "repeat, mirror or clamp",
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    const ALL: [Wrap; 3] = [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp];

    #[test]
    fn indices_wrap_by_hand() {
        let n = 4;
        let repeat: Vec<usize> = (-5..9).map(|i| Wrap::Repeat.index(i, n)).collect();
        assert_eq!(repeat, [3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]);
        let mirror: Vec<usize> = (-5..9).map(|i| Wrap::Mirror.index(i, n)).collect();
        assert_eq!(mirror, [3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0]);
        let clamp: Vec<usize> = (-5..9).map(|i| Wrap::Clamp.index(i, n)).collect();
        assert_eq!(clamp, [0, 0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3, 3]);
    }

    /// The taps equal those of the unfolded coordinate, wrapped index by index in f64.
    #[test]
    fn linear_taps_match_wrapped_indices_of_the_unfolded_coordinate() {
        let mut rng = Pcg32::new(7, 1);
        for n in [1u32, 2, 3, 5, 8, 64] {
            for wrap in ALL {
                for _ in 0..2000 {
                    let coord = (rng.next_f32() - 0.5) * 12.0;
                    let (i0, i1, w) = wrap.linear_taps(coord, n, n as f32);
                    let s = coord as f64 * n as f64 - 0.5;
                    let fl = s.floor();
                    let (want0, want1) = (wrap.index(fl as i64, n), wrap.index(fl as i64 + 1, n));
                    let mut want_w = s - fl;
                    // Where both taps read one texel the weight is immaterial.
                    let same = want0 == want1 && i0 == i1;
                    // The mirror reflects the coordinate: the taps come in the other order.
                    if (i0, i1) == (want1, want0) && i0 != i1 {
                        want_w = 1.0 - want_w;
                        assert!((w as f64 - want_w).abs() < 1e-4, "{wrap} n {n} {coord}");
                        continue;
                    }
                    assert!(
                        same || (i0, i1) == (want0, want1),
                        "{wrap} n {n} coord {coord}: ({i0}, {i1}) vs ({want0}, {want1})"
                    );
                    if !same {
                        assert!(
                            (w as f64 - want_w).abs() < 1e-4,
                            "{wrap} n {n} coord {coord}: weight {w} vs {want_w}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn taps_stay_in_range_on_any_input() {
        for wrap in ALL {
            for coord in [
                f32::NAN,
                f32::INFINITY,
                f32::NEG_INFINITY,
                f32::MAX,
                -f32::MAX,
                1e30,
                -1e-30,
                -0.0,
                1.0,
            ] {
                for n in [1, 7, 32768] {
                    let (i0, i1, _) = wrap.linear_taps(coord, n, n as f32);
                    assert!(i0 < n as usize && i1 < n as usize, "{wrap} {coord} {n}");
                }
            }
        }
    }

    #[test]
    fn names_parse_and_print() {
        for wrap in ALL {
            assert_eq!(wrap.name().parse::<Wrap>(), Ok(wrap));
            assert_eq!(wrap.to_string(), wrap.name());
        }
        assert!("periodic".parse::<Wrap>().is_err());
    }
}
