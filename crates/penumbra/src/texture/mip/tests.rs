use super::*;
use crate::sampling::Pcg32;
use crate::texture::Wrap;

const WRAPS: [Wrap; 3] = [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp];

fn random_u8(n: usize, seed: u64) -> Vec<u8> {
    let mut rng = Pcg32::new(seed, 9);
    (0..n).map(|_| (rng.next_u32() >> 24) as u8).collect()
}

fn random_u16(n: usize, seed: u64) -> Vec<u16> {
    let mut rng = Pcg32::new(seed, 9);
    (0..n).map(|_| (rng.next_u32() >> 16) as u16).collect()
}

/// The centre of texel (i, j) of a `w` x `h` level in uv.
fn centre(i: i64, j: i64, w: u32, h: u32) -> Vec2 {
    Vec2::new(
        (i as f32 + 0.5) / w as f32,
        1.0 - (j as f32 + 0.5) / h as f32,
    )
}

fn close(a: Vec4, b: Vec4, tolerance: f32) -> bool {
    (a - b).abs().max_element() <= tolerance
}

#[test]
fn bilinear_reads_each_texel_at_its_centre_in_every_wrap_mode() {
    let (w, h) = (5u32, 3u32);
    let image = MipImage::from_u8(w, h, 4, random_u8(60, 1), ColorSpace::Srgb).unwrap();
    for j in 0..h as i64 {
        for i in 0..w as i64 {
            let want = image.texel(0, i, j, Wrap::Clamp);
            let c = centre(i, j, w, h);
            for wrap in WRAPS {
                let got = image.bilinear(0, c, wrap);
                assert!(close(got, want, 1e-5), "{wrap} ({i}, {j}): {got} vs {want}");
            }
            // Whole periods away, negative ones included.
            for (du, dv) in [(1.0, 0.0), (-1.0, 3.0), (-4.0, -2.0), (7.0, -1.0)] {
                let shifted = c + Vec2::new(du, dv);
                let got = image.bilinear(0, shifted, Wrap::Repeat);
                assert!(close(got, want, 1e-5), "repeat {shifted}: {got} vs {want}");
                let mirrored = c + 2.0 * Vec2::new(du, dv);
                let got = image.bilinear(0, mirrored, Wrap::Mirror);
                assert!(close(got, want, 1e-5), "mirror {mirrored}: {got} vs {want}");
            }
            // Across an odd number of edges the mirror reads the reflected column (and row).
            let reflected = image.texel(0, w as i64 - 1 - i, j, Wrap::Clamp);
            for u in [-c.x, 2.0 - c.x, -2.0 - c.x] {
                let got = image.bilinear(0, Vec2::new(u, c.y), Wrap::Mirror);
                assert!(close(got, want, 1e-5), "mirror u {u}: {got} vs {want}");
            }
            for u in [1.0 + c.x, -1.0 - c.x] {
                let got = image.bilinear(0, Vec2::new(u, c.y), Wrap::Mirror);
                assert!(close(got, reflected, 1e-5), "mirror u {u}: {got}");
            }
            let reflected_row = image.texel(0, i, h as i64 - 1 - j, Wrap::Clamp);
            let got = image.bilinear(0, Vec2::new(c.x, -c.y), Wrap::Mirror);
            assert!(close(got, want, 1e-5), "mirror v {}", -c.y);
            let got = image.bilinear(0, Vec2::new(c.x, 1.0 + c.y), Wrap::Mirror);
            assert!(close(got, reflected_row, 1e-5), "mirror v {}", 1.0 + c.y);
            // Clamped beyond the edges: the edge texels.
            let left = image.bilinear(0, Vec2::new(-3.0, c.y), Wrap::Clamp);
            assert!(close(left, image.texel(0, 0, j, Wrap::Clamp), 1e-5));
            let right = image.bilinear(0, Vec2::new(7.5, c.y), Wrap::Clamp);
            assert!(close(
                right,
                image.texel(0, w as i64 - 1, j, Wrap::Clamp),
                1e-5
            ));
            let below = image.bilinear(0, Vec2::new(c.x, -2.0), Wrap::Clamp);
            assert!(close(
                below,
                image.texel(0, i, h as i64 - 1, Wrap::Clamp),
                1e-5
            ));
        }
    }
}

#[test]
fn bilinear_halfway_between_texels_is_their_mean() {
    let (w, h) = (4u32, 4u32);
    let image = MipImage::from_u16(w, h, 3, random_u16(48, 2), ColorSpace::Srgb).unwrap();
    let t = |i, j| image.texel(0, i, j, Wrap::Repeat);
    for j in 0..h as i64 {
        for i in 0..w as i64 {
            let c = centre(i, j, w, h);
            let right = image.bilinear(0, c + Vec2::new(0.5 / w as f32, 0.0), Wrap::Repeat);
            assert!(
                close(right, 0.5 * (t(i, j) + t(i + 1, j)), 1e-5),
                "({i}, {j})"
            );
            // Half a texel down in v is half a row further from the top.
            let down = image.bilinear(0, c - Vec2::new(0.0, 0.5 / h as f32), Wrap::Repeat);
            assert!(
                close(down, 0.5 * (t(i, j) + t(i, j + 1)), 1e-5),
                "({i}, {j})"
            );
            let corner = c + Vec2::new(0.5 / w as f32, -0.5 / h as f32);
            let mean4 = 0.25 * (t(i, j) + t(i + 1, j) + t(i, j + 1) + t(i + 1, j + 1));
            assert!(close(image.bilinear(0, corner, Wrap::Repeat), mean4, 1e-5));
        }
    }
}

#[test]
fn trilinear_at_an_integer_level_is_bilinear_there() {
    let image = MipImage::from_u8(37, 23, 3, random_u8(37 * 23 * 3, 3), ColorSpace::Srgb).unwrap();
    let last = image.levels() - 1;
    let mut rng = Pcg32::new(4, 4);
    for _ in 0..200 {
        let uv = Vec2::new(rng.next_f32() * 3.0 - 1.0, rng.next_f32() * 3.0 - 1.0);
        for wrap in WRAPS {
            for level in 0..=last {
                assert_eq!(
                    image.trilinear(uv, wrap, level as f32),
                    image.bilinear(level, uv, wrap)
                );
            }
            let (fine, coarse) = (image.bilinear(1, uv, wrap), image.bilinear(2, uv, wrap));
            let between = image.trilinear(uv, wrap, 1.25);
            assert!(close(between, 0.75 * fine + 0.25 * coarse, 1e-6));
            for below in [-0.5, -1e9, f32::NEG_INFINITY, f32::NAN] {
                assert_eq!(
                    image.trilinear(uv, wrap, below),
                    image.bilinear(0, uv, wrap)
                );
            }
            for beyond in [last as f32 + 0.5, 1e9, f32::INFINITY] {
                assert_eq!(
                    image.trilinear(uv, wrap, beyond),
                    image.bilinear(last, uv, wrap)
                );
            }
        }
    }
}

#[test]
fn levels_halve_down_to_one_texel() {
    let image = MipImage::from_u8(37, 23, 1, vec![0; 37 * 23], ColorSpace::Linear).unwrap();
    let sizes: Vec<(u32, u32)> = (0..image.levels()).map(|l| image.level_size(l)).collect();
    assert_eq!(sizes, [(37, 23), (18, 11), (9, 5), (4, 2), (2, 1), (1, 1)]);
    assert_eq!(image.level_size(99), (1, 1), "beyond the last: the last");
    let single = MipImage::from_u8(1, 1, 1, vec![7], ColorSpace::Linear).unwrap();
    assert_eq!(single.levels(), 1);
}

/// The sRGB decoding as the standard writes it, apart from the module's own.
fn srgb(encoded: f64) -> f64 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// The largest step between neighbouring codes, decoded: how far one rounding can move a
/// texel (the mean moves no further).
fn largest_step(max: u32, space: ColorSpace) -> f64 {
    match space {
        ColorSpace::Linear => 1.0 / max as f64,
        ColorSpace::Srgb => 1.0 - srgb((max - 1) as f64 / max as f64),
    }
}

/// Each level's mean, per channel of RGBA, from the exact accessor.
fn level_mean(image: &MipImage, level: usize) -> [f64; 4] {
    let (w, h) = image.level_size(level);
    let mut sum = [0.0f64; 4];
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let t = image.texel(level, x, y, Wrap::Clamp);
            for (s, v) in sum.iter_mut().zip(t.to_array()) {
                *s += v as f64;
            }
        }
    }
    sum.map(|s| s / (w as f64 * h as f64))
}

/// The mean of the raw codes decoded by the closed forms, as RGBA.
fn raw_mean(codes: &[u32], max: u32, channels: usize, space: ColorSpace) -> [f64; 4] {
    let decode = |c: usize, code: u32| {
        let unit = code as f64 / max as f64;
        let alpha = (channels == 2 && c == 1) || (channels == 4 && c == 3);
        if alpha || space == ColorSpace::Linear {
            unit
        } else {
            srgb(unit)
        }
    };
    let mut sum = [0.0f64; 4];
    for texel in codes.chunks_exact(channels) {
        let v: Vec<f64> = texel
            .iter()
            .enumerate()
            .map(|(c, &k)| decode(c, k))
            .collect();
        let rgba = match channels {
            1 => [v[0], v[0], v[0], 1.0],
            2 => [v[0], v[0], v[0], v[1]],
            3 => [v[0], v[1], v[2], 1.0],
            _ => [v[0], v[1], v[2], v[3]],
        };
        for (s, x) in sum.iter_mut().zip(rgba) {
            *s += x;
        }
    }
    let n = (codes.len() / channels) as f64;
    sum.map(|s| s / n)
}

#[test]
fn every_level_keeps_the_mean_of_a_random_image() {
    let sizes = [(37u32, 23u32), (64, 64), (1, 17), (33, 1), (6, 5), (3, 3)];
    let mut seed = 10;
    for (w, h) in sizes {
        for channels in 1..=4usize {
            for space in [ColorSpace::Srgb, ColorSpace::Linear] {
                seed += 1;
                let n = w as usize * h as usize * channels;
                let (image, codes, max) = if seed % 3 == 0 {
                    let data = random_u16(n, seed);
                    let codes = data.iter().map(|&c| c as u32).collect::<Vec<_>>();
                    (
                        MipImage::from_u16(w, h, channels, data, space),
                        codes,
                        65535,
                    )
                } else {
                    let data = random_u8(n, seed);
                    let codes = data.iter().map(|&c| c as u32).collect::<Vec<_>>();
                    (MipImage::from_u8(w, h, channels, data, space), codes, 255)
                };
                let image = image.unwrap();
                let want = raw_mean(&codes, max, channels, space);
                let tolerance = largest_step(max, space) + 1e-6;
                for level in 0..image.levels() {
                    let got = level_mean(&image, level);
                    for c in 0..4 {
                        assert!(
                            (got[c] - want[c]).abs() <= tolerance,
                            "{w}x{h}x{channels} {space} {max}: level {level} channel {c}: \
                             mean {} vs {}",
                            got[c],
                            want[c]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn an_odd_row_averages_all_of_its_texels() {
    // Three texels into one: their mean, not that of the first two.
    let image = MipImage::from_u8(3, 1, 1, vec![0, 0, 255], ColorSpace::Linear).unwrap();
    let top = image.texel(1, 0, 0, Wrap::Clamp).x;
    assert!((top - 85.0 / 255.0).abs() < 1e-6, "{top}");
    // Five into two: [0, 2.5) and [2.5, 5), the middle texel split between them.
    let image = MipImage::from_u8(5, 1, 1, vec![0, 0, 250, 0, 0], ColorSpace::Linear).unwrap();
    for x in 0..2 {
        let t = image.texel(1, x, 0, Wrap::Clamp).x;
        assert!((t - 50.0 / 255.0).abs() < 1e-6, "texel {x}: {t}");
    }
}

#[test]
fn levels_are_filtered_in_linear_space() {
    // Black and white sRGB texels average to linear 0.5, which sRGB stores as code 188.
    let image = MipImage::from_u8(2, 1, 1, vec![0, 255], ColorSpace::Srgb).unwrap();
    let mean = image.texel(1, 0, 0, Wrap::Clamp).x as f64;
    assert!((mean - srgb(188.0 / 255.0)).abs() < 1e-6, "{mean}");
    assert!((mean - 0.5).abs() < largest_step(255, ColorSpace::Srgb));
}

#[test]
fn sixteen_bit_texels_keep_their_precision() {
    let data = vec![1000u16, 1001, 65534, 65535];
    let image = MipImage::from_u16(4, 1, 1, data.clone(), ColorSpace::Linear).unwrap();
    assert_eq!(image.bits_per_channel(), 16);
    for (x, code) in data.iter().enumerate() {
        let t = image.texel(0, x as i64, 0, Wrap::Clamp).x as f64;
        assert!((t - *code as f64 / 65535.0).abs() < 1e-7, "{code}: {t}");
    }
    let a = image.texel(0, 0, 0, Wrap::Clamp).x;
    let b = image.texel(0, 1, 0, Wrap::Clamp).x;
    assert!(b > a, "neighbouring 16-bit codes stay apart");
}

#[test]
fn raw_texels_of_the_wrong_shape_are_refused() {
    let space = ColorSpace::Linear;
    let cases = [
        MipImage::from_u8(0, 4, 1, vec![], space),
        MipImage::from_u8(4, 0, 1, vec![], space),
        MipImage::from_u8(2, 2, 0, vec![], space),
        MipImage::from_u8(2, 2, 5, vec![0; 20], space),
        MipImage::from_u8(2, 2, 3, vec![0; 11], space),
        MipImage::from_u8(MAX_SIDE + 1, 1, 1, vec![0; 4], space),
        MipImage::from_u16(2, 2, 4, vec![0; 17], space),
    ];
    for case in cases {
        let e = case.unwrap_err();
        assert!(matches!(e, Error::Texture { .. }), "{e:?}");
        assert!(e.to_string().starts_with("texels in memory: "), "{e}");
    }
    let e = MipImage::from_u8(2, 2, 3, vec![0; 11], space).unwrap_err();
    assert!(e.to_string().contains("11 values") && e.to_string().contains("12 expected"));
}

#[test]
fn memory_counts_every_level() {
    let image = MipImage::from_u8(64, 32, 4, vec![9; 64 * 32 * 4], ColorSpace::Srgb).unwrap();
    let texel_bytes: usize = (0..image.levels())
        .map(|l| {
            let (w, h) = image.level_size(l);
            (w * h * 4) as usize
        })
        .sum();
    assert_eq!(
        texel_bytes,
        (64 * 32 + 32 * 16 + 16 * 8 + 8 * 4 + 4 * 2 + 2 + 1) * 4
    );
    let bytes = image.memory_bytes();
    assert!(
        bytes >= texel_bytes && bytes < texel_bytes + 1024,
        "{bytes}"
    );
    let wide = MipImage::from_u16(64, 32, 4, vec![9; 64 * 32 * 4], ColorSpace::Srgb).unwrap();
    assert!(wide.memory_bytes() >= 2 * texel_bytes);
}

#[test]
fn level_codes_decode_through_the_tables_to_the_texels() {
    // What the GPU backend uploads: every level's codes and the two tables, which must give
    // `texel` exactly, for both precisions and colour spaces.
    let rgba: Vec<u8> = (0..5 * 3 * 4).map(|i| (i * 37 % 256) as u8).collect();
    let grey_alpha: Vec<u16> = (0..6 * 4 * 2).map(|i| (i * 9973 % 65536) as u16).collect();
    let images = [
        MipImage::from_u8(5, 3, 4, rgba, ColorSpace::Srgb).unwrap(),
        MipImage::from_u16(6, 4, 2, grey_alpha, ColorSpace::Linear).unwrap(),
    ];
    for image in &images {
        let channels = image.channels();
        for level in 0..image.levels() {
            let (w, h) = image.level_size(level);
            let code = |k: usize| match image.level_codes(level) {
                LevelCodes::U8(c) => c[k] as usize,
                LevelCodes::U16(c) => c[k] as usize,
            };
            for y in 0..h as usize {
                for x in 0..w as usize {
                    let texel = image.texel(level, x as i64, y as i64, Wrap::Clamp);
                    let start = (y * w as usize + x) * channels;
                    let colour = image.decode_table(false)[code(start)];
                    assert_eq!(colour, texel.x, "level {level} ({x}, {y})");
                    let alpha = image.decode_table(true)[code(start + channels - 1)];
                    assert_eq!(alpha, texel.w, "level {level} ({x}, {y}) alpha");
                }
            }
        }
    }
}
