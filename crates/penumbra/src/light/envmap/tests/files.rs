//! Reading environment images: the texels of a file land where the documented mapping puts
//! them, and unreadable files are refused naming the file.

use super::*;
use std::path::PathBuf;

/// A scratch file of this test's own.
fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("penumbra-envmap-{}-{name}", std::process::id()))
}

/// A Radiance HDR file of `w x h` texels, row 0 first.
fn hdr_bytes(w: usize, h: usize, rgb: &[f32]) -> Vec<u8> {
    let pixels: Vec<image::Rgb<f32>> = rgb
        .chunks_exact(3)
        .map(|c| image::Rgb([c[0], c[1], c[2]]))
        .collect();
    let mut bytes = Vec::new();
    image::codecs::hdr::HdrEncoder::new(&mut bytes)
        .encode(&pixels, w, h)
        .unwrap();
    bytes
}

/// The direction of texel (i, j) of a `w x h` map, nudged off the poles (where every column
/// meets).
fn texel_centre(i: usize, j: usize, w: usize, h: usize) -> Vec3 {
    let v = (j as f64 / (h - 1) as f64).clamp(1e-6, 1.0 - 1e-6);
    documented_direction((i as f64 + 0.5) / w as f64, v)
}

#[test]
fn an_hdr_file_loads_with_its_top_row_up() {
    // Powers of two, exact in RGBE.
    let (w, h) = (4, 3);
    let rgb: Vec<f32> = (0..3 * w * h)
        .map(|k| (1u32 << (k % 5)) as f32 / 4.0)
        .collect();
    let path = scratch("ok.hdr");
    std::fs::write(&path, hdr_bytes(w, h, &rgb)).unwrap();
    let env = EnvironmentLight::load(&path, 2.0, 0.0);
    std::fs::remove_file(&path).unwrap();
    let env = env.unwrap();
    for j in 0..h {
        for i in 0..w {
            let expected = texel(&rgb, w, i, j) * 2.0;
            assert_close(
                env.radiance(texel_centre(i, j, w, h)),
                expected,
                1e-4,
                "texel",
            );
        }
    }
}

#[test]
fn an_exr_file_loads_refusing_nan_and_clamping_negative_texels() {
    let (w, h) = (3, 4);
    let mut image = crate::film::Image::new(w as u32, h as u32);
    for (k, p) in image.pixels.iter_mut().enumerate() {
        *p = Vec3::new(k as f32, 1.0, 0.5);
    }
    image.pixels[w + 2] = Vec3::new(-5.0, 1.0, 0.5);
    let path = scratch("ok.exr");
    std::fs::write(&path, image.to_exr().unwrap()).unwrap();
    let env = EnvironmentLight::load(&path, 1.0, 0.0);
    image.pixels[2 * w + 1].y = f32::NAN;
    let nan_path = scratch("nan.exr");
    std::fs::write(&nan_path, image.to_exr().unwrap()).unwrap();
    let nan = EnvironmentLight::load(&nan_path, 1.0, 0.0);
    std::fs::remove_file(&path).unwrap();
    std::fs::remove_file(&nan_path).unwrap();
    let env = env.unwrap();
    for j in 0..h {
        for i in 0..w {
            let k = j * w + i;
            let expected = if k == w + 2 {
                Vec3::new(0.0, 1.0, 0.5)
            } else {
                Vec3::new(k as f32, 1.0, 0.5)
            };
            assert_close(
                env.radiance(texel_centre(i, j, w, h)),
                expected,
                1e-4,
                "texel",
            );
        }
    }
    let message = nan.unwrap_err().to_string();
    assert!(
        message.contains(&nan_path.display().to_string()),
        "{message}"
    );
    assert!(
        message.contains("texel (1, 2)") && message.contains("NaN"),
        "{message}"
    );
}

#[test]
fn unreadable_files_are_refused_naming_the_file() {
    let expect_error = |path: &PathBuf, bytes: Option<&[u8]>, needle: &str| {
        if let Some(b) = bytes {
            std::fs::write(path, b).unwrap();
        }
        let result = EnvironmentLight::load(path, 1.0, 0.0);
        if bytes.is_some() {
            std::fs::remove_file(path).unwrap();
        }
        let message = result.unwrap_err().to_string();
        assert!(message.contains(&path.display().to_string()), "{message}");
        assert!(message.contains(needle), "{needle}: {message}");
    };
    expect_error(&scratch("missing.hdr"), None, "cannot read");
    expect_error(
        &scratch("garbage.hdr"),
        Some(b"not an image at all"),
        "Radiance",
    );
    let whole = hdr_bytes(8, 8, &random_texels(8, 8, 14));
    let truncated = &whole[..whole.len() / 2];
    expect_error(&scratch("truncated.hdr"), Some(truncated), "decode");
    let huge = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 40000 +X 40000\n";
    expect_error(&scratch("huge.hdr"), Some(huge), "too large");
    let empty = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 4\n";
    expect_error(&scratch("empty.hdr"), Some(empty), "no texels");
    expect_error(
        &scratch("garbage.exr"),
        Some(b"not an image at all"),
        "OpenEXR",
    );
    let unknown = "unknown environment map format";
    expect_error(&scratch("picture.png"), Some(b"x"), unknown);
}
