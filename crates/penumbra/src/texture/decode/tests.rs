use super::*;
use crate::math::{Vec2, Vec4};
use crate::sampling::Pcg32;
use crate::texture::Wrap;
use image::{ImageBuffer, Luma, LumaA, Rgb, Rgba};
use std::path::PathBuf;

/// A scratch folder of this process for the files a test writes.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "penumbra-texture-decode-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn random_codes<T: TryFrom<u32>>(n: usize, max: u32, seed: u64) -> Vec<T> {
    let mut rng = Pcg32::new(seed, 3);
    (0..n)
        .map(|_| {
            let v = ((rng.next_u32() as u64 * (max as u64 + 1)) >> 32) as u32;
            T::try_from(v).ok().unwrap()
        })
        .collect()
}

/// The closed-form decoding of one code, for comparison with the tables.
fn decoded(code: u32, max: u32, alpha: bool, space: ColorSpace) -> f32 {
    let unit = code as f64 / max as f64;
    let linear = if alpha || space == ColorSpace::Linear {
        unit
    } else if unit <= 0.04045 {
        unit / 12.92
    } else {
        ((unit + 0.055) / 1.055).powf(2.4)
    };
    linear as f32
}

/// The RGBA that texel `index` of `codes` (`channels` per texel) should decode to.
fn expected(codes: &[u32], index: usize, channels: usize, max: u32, space: ColorSpace) -> Vec4 {
    let t = &codes[index * channels..(index + 1) * channels];
    let c = |k: usize| decoded(t[k], max, false, space);
    let a = |k: usize| decoded(t[k], max, true, space);
    match channels {
        1 => Vec4::new(c(0), c(0), c(0), 1.0),
        2 => Vec4::new(c(0), c(0), c(0), a(1)),
        3 => Vec4::new(c(0), c(1), c(2), 1.0),
        _ => Vec4::new(c(0), c(1), c(2), a(3)),
    }
}

/// Every texel of level 0 of `image` against the codes written, rows from the top.
fn assert_texels(image: &MipImage, codes: &[u32], max: u32, tolerance: f32, what: &str) {
    let (w, h) = (image.width(), image.height());
    let channels = image.channels();
    for y in 0..h {
        for x in 0..w {
            let got = image.texel(0, x as i64, y as i64, Wrap::Clamp);
            let index = (y * w + x) as usize;
            let want = expected(codes, index, channels, max, image.color_space());
            assert!(
                (got - want).abs().max_element() <= tolerance,
                "{what} texel ({x}, {y}): {got} vs {want}"
            );
        }
    }
}

#[test]
fn png_files_of_every_layout_decode_exactly() {
    let dir = scratch("png");
    let (w, h) = (7u32, 5u32);
    let n = (w * h) as usize;
    for space in [ColorSpace::Srgb, ColorSpace::Linear] {
        for channels in 1..=4usize {
            for bits in [8u32, 16] {
                let max = (1u32 << bits) - 1;
                let path = dir.join(format!("c{channels}-{bits}.png"));
                let codes: Vec<u32> = random_codes(n * channels, max, (channels as u64) << bits);
                if bits == 8 {
                    let data: Vec<u8> = codes.iter().map(|&c| c as u8).collect();
                    save_u8(&path, w, h, channels, data);
                } else {
                    let data: Vec<u16> = codes.iter().map(|&c| c as u16).collect();
                    save_u16(&path, w, h, channels, data);
                }
                let image = MipImage::open(&path, space).unwrap();
                let what = format!("{space} {channels} channels, {bits} bits");
                assert_eq!((image.width(), image.height()), (w, h), "{what}");
                assert_eq!(image.channels(), channels, "{what}");
                assert_eq!(image.bits_per_channel(), bits, "{what}");
                assert_texels(&image, &codes, max, 1e-7, &what);
                // The first row of the file is the top of the image: v near 1.
                let top_left = image.bilinear(
                    0,
                    Vec2::new(0.5 / w as f32, 1.0 - 0.5 / h as f32),
                    Wrap::Clamp,
                );
                let want = expected(&codes, 0, channels, max, space);
                assert!((top_left - want).abs().max_element() < 1e-5, "{what}");
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn save_u8(path: &Path, w: u32, h: u32, channels: usize, data: Vec<u8>) {
    match channels {
        1 => ImageBuffer::<Luma<u8>, _>::from_raw(w, h, data)
            .unwrap()
            .save(path),
        2 => ImageBuffer::<LumaA<u8>, _>::from_raw(w, h, data)
            .unwrap()
            .save(path),
        3 => ImageBuffer::<Rgb<u8>, _>::from_raw(w, h, data)
            .unwrap()
            .save(path),
        _ => ImageBuffer::<Rgba<u8>, _>::from_raw(w, h, data)
            .unwrap()
            .save(path),
    }
    .unwrap();
}

fn save_u16(path: &Path, w: u32, h: u32, channels: usize, data: Vec<u16>) {
    match channels {
        1 => ImageBuffer::<Luma<u16>, _>::from_raw(w, h, data)
            .unwrap()
            .save(path),
        2 => ImageBuffer::<LumaA<u16>, _>::from_raw(w, h, data)
            .unwrap()
            .save(path),
        3 => ImageBuffer::<Rgb<u16>, _>::from_raw(w, h, data)
            .unwrap()
            .save(path),
        _ => ImageBuffer::<Rgba<u16>, _>::from_raw(w, h, data)
            .unwrap()
            .save(path),
    }
    .unwrap();
}

#[test]
fn sixteen_bit_pngs_keep_their_precision() {
    let dir = scratch("png16");
    let path = dir.join("ramp.png");
    // Neighbouring 16-bit codes that 8 bits would merge.
    let codes: Vec<u16> = (0..16).map(|i| 30000 + i).collect();
    save_u16(&path, 16, 1, 1, codes.clone());
    let image = MipImage::open(&path, ColorSpace::Linear).unwrap();
    assert_eq!(image.bits_per_channel(), 16);
    for (x, &code) in codes.iter().enumerate() {
        let t = image.texel(0, x as i64, 0, Wrap::Clamp).x as f64;
        // Within f32 rounding, far below the 1.5e-5 of a 16-bit step.
        assert!((t - code as f64 / 65535.0).abs() < 1e-7, "code {code}: {t}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tga_files_decode_exactly_with_their_rows_from_the_top() {
    let dir = scratch("tga");
    let (w, h) = (6u32, 4u32);
    for channels in [1usize, 3, 4] {
        let path = dir.join(format!("c{channels}.tga"));
        let codes: Vec<u32> = random_codes((w * h) as usize * channels, 255, channels as u64);
        save_u8(
            &path,
            w,
            h,
            channels,
            codes.iter().map(|&c| c as u8).collect(),
        );
        let image = MipImage::open(&path, ColorSpace::Srgb).unwrap();
        assert_eq!(image.channels(), channels);
        assert_texels(&image, &codes, 255, 1e-7, &format!("TGA {channels}"));
    }
    // TGA has no signature: an upper-case extension still names it.
    let upper = dir.join("UPPER.TGA");
    save_u8(&upper, 2, 1, 3, vec![1, 2, 3, 4, 5, 6]);
    assert_eq!(MipImage::open(&upper, ColorSpace::Srgb).unwrap().width(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn jpeg_files_decode_to_their_colours() {
    let dir = scratch("jpeg");
    let rgb = dir.join("solid.jpg");
    let colour = [200u8, 100, 50];
    let data: Vec<u8> = colour.iter().copied().cycle().take(16 * 8 * 3).collect();
    save_u8(&rgb, 16, 8, 3, data);
    let image = MipImage::open(&rgb, ColorSpace::Srgb).unwrap();
    assert_eq!(
        (image.width(), image.height(), image.channels()),
        (16, 8, 3)
    );
    let got = image.texel(0, 5, 3, Wrap::Clamp);
    for (k, &code) in colour.iter().enumerate() {
        // JPEG is lossy: a flat colour comes back within a few codes.
        let (lo, hi) = (
            decoded(code as u32 - 3, 255, false, ColorSpace::Srgb),
            decoded(code as u32 + 3, 255, false, ColorSpace::Srgb),
        );
        assert!(got[k] >= lo && got[k] <= hi, "channel {k}: {}", got[k]);
    }
    assert_eq!(got.w, 1.0);
    // Grey JPEG, with an upper-case extension (as Sponza's files have).
    let grey = dir.join("grey.JPG");
    save_u8(&grey, 8, 8, 1, vec![90; 64]);
    let image = MipImage::open(&grey, ColorSpace::Linear).unwrap();
    assert_eq!(image.channels(), 1);
    assert!((image.texel(0, 3, 3, Wrap::Clamp).x - 90.0 / 255.0).abs() < 3.0 / 255.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_content_names_the_format_whatever_the_extension() {
    let dir = scratch("content");
    let png = dir.join("real.png");
    save_u8(&png, 3, 2, 1, vec![0, 50, 100, 150, 200, 250]);
    let misnamed = dir.join("misnamed.jpg");
    std::fs::copy(&png, &misnamed).unwrap();
    let no_extension = dir.join("texture");
    std::fs::copy(&png, &no_extension).unwrap();
    for path in [misnamed, no_extension] {
        let image = MipImage::open(&path, ColorSpace::Linear).unwrap();
        assert!((image.texel(0, 2, 1, Wrap::Clamp).x - 250.0 / 255.0).abs() < 1e-7);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A PNG chunk with its CRC (ISO 3309, as PNG specifies it).
fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut crc = 0xffff_ffffu32;
    for &byte in kind.iter().chain(data) {
        crc ^= byte as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                0xedb8_8320 ^ (crc >> 1)
            } else {
                crc >> 1
            };
        }
    }
    let mut out = (data.len() as u32).to_be_bytes().to_vec();
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    out.extend_from_slice(&(!crc).to_be_bytes());
    out
}

/// A PNG that declares `w` x `h` texels (8-bit RGBA, or 16-bit for `deep`) and holds none.
fn png_header(w: u32, h: u32, deep: bool) -> Vec<u8> {
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[if deep { 16 } else { 8 }, 6, 0, 0, 0]);
    let mut file = b"\x89PNG\r\n\x1a\n".to_vec();
    file.extend(chunk(b"IHDR", &ihdr));
    // The start of a zlib stream: decoders read the header up to the first IDAT.
    file.extend(chunk(b"IDAT", &[0x78, 0x9c]));
    file.extend(chunk(b"IEND", &[]));
    file
}

/// A TGA header declaring `w` x `h` true-colour texels, with no texels.
fn tga_header(w: u16, h: u16) -> Vec<u8> {
    let mut header = vec![0u8, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0];
    header.extend_from_slice(&w.to_le_bytes());
    header.extend_from_slice(&h.to_le_bytes());
    header.extend_from_slice(&[24, 0x20]);
    header
}

#[test]
fn bad_files_are_refused_with_errors_naming_them() {
    let dir = scratch("bad");
    let good = dir.join("good.png");
    save_u8(&good, 64, 64, 3, random_codes::<u8>(64 * 64 * 3, 255, 5));
    let bytes = std::fs::read(&good).unwrap();
    let mut corrupt = bytes.clone();
    for b in &mut corrupt[60..200] {
        *b ^= 0x5a;
    }
    let mut cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty.png", vec![], "empty"),
        (
            "truncated.png",
            bytes[..bytes.len() / 2].to_vec(),
            "corrupt or truncated",
        ),
        ("corrupt.png", corrupt, ""),
        ("header-only.png", bytes[..40].to_vec(), ""),
        ("noise.png", random_codes::<u8>(500, 255, 6), ""),
        (
            "noise.xyz",
            random_codes::<u8>(500, 255, 7),
            "unknown image format",
        ),
        ("wide.png", png_header(40000, 1, false), "limit"),
        ("zero.png", png_header(0, 10, false), ""),
        ("huge.png", png_header(30000, 30000, true), "limit"),
        ("huge.tga", tga_header(65535, 65535), "limit"),
        ("short.tga", tga_header(100, 100), ""),
        (
            "float.hdr",
            b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 1\n\x80\x80\x80\x80".to_vec(),
            "hdr",
        ),
    ];
    cases.push(("text.jpg", b"not a jpeg at all".to_vec(), ""));
    for (name, content, says) in cases {
        let path = dir.join(name);
        std::fs::write(&path, content).unwrap();
        let e = MipImage::open(&path, ColorSpace::Srgb).unwrap_err();
        let message = e.to_string();
        assert!(matches!(e, Error::Texture { .. }), "{name}: {e:?}");
        assert!(
            message.starts_with(&path.display().to_string()),
            "{name}: {message}"
        );
        assert!(
            message.contains(says),
            "{name}: `{message}` should say `{says}`"
        );
    }
    let missing = dir.join("missing.png");
    let e = MipImage::open(&missing, ColorSpace::Srgb).unwrap_err();
    assert!(matches!(e, Error::Read { .. }), "{e:?}");
    assert!(e.to_string().contains("missing.png"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The textures of the shared models, where they are present.
#[test]
fn shared_model_textures_decode() {
    let manifest = env!("CARGO_MANIFEST_DIR");
    let files = [
        ("models/sponza/KAMEN.JPG", ColorSpace::Srgb),
        ("models/sponza/sp_luk-bump.JPG", ColorSpace::Linear),
        ("models/sibenik/kamen.png", ColorSpace::Srgb),
    ];
    for (rel, space) in files {
        let Some(path) = crate::test_support::shared_path(manifest, rel) else {
            continue;
        };
        let image = MipImage::open(&path, space).unwrap();
        let (w, h) = (image.width(), image.height());
        assert!(w >= 64 && h >= 64, "{rel}: {w} x {h}");
        assert_eq!(image.levels() as u32, w.max(h).ilog2() + 1, "{rel}");
        assert_eq!(image.level_size(image.levels() - 1), (1, 1));
        let mean = image.texel(image.levels() - 1, 0, 0, Wrap::Clamp);
        let rgb = mean.truncate();
        assert!(
            rgb.min_element() > 0.0 && rgb.max_element() < 1.0,
            "{rel}: {mean}"
        );
        assert_eq!(mean.w, 1.0, "{rel}");
        // Compact storage: about 4/3 of the file's texels at their own precision.
        let texels = (w * h) as usize * image.channels() * image.bits_per_channel() as usize / 8;
        assert!(image.memory_bytes() < texels * 4 / 3 + 4096, "{rel}");
    }
}
