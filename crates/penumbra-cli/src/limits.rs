//! Resource limits checked before work starts (see `docs/robustness.md`).

use crate::Failure;

/// Bytes per pixel the render holds at its peak: the f64 accumulator (24) and one pass of
/// per-tile sums collected before they are added (24). The final image (12), its 8-bit copy
/// (3) and the PNG (about 3) come after the pass sums are freed, so they fit in the same peak.
pub const RENDER_BYTES_PER_PIXEL: u64 = 48;
/// Extra bytes per pixel while a checkpoint is made or read: a copy of the accumulator and
/// the file's bytes.
pub const CHECKPOINT_BYTES_PER_PIXEL: u64 = 48;
/// The default of `--max-memory`.
pub const DEFAULT_MAX_MEMORY: &str = "4G";

/// Estimated peak bytes of a render's image buffers.
pub fn image_bytes(width: u32, height: u32, checkpointing: bool) -> u64 {
    let per_pixel = RENDER_BYTES_PER_PIXEL
        + if checkpointing {
            CHECKPOINT_BYTES_PER_PIXEL
        } else {
            0
        };
    // At most (2^32)^2 * 96 < 2^71: saturate rather than wrap.
    (width as u64)
        .saturating_mul(height as u64)
        .saturating_mul(per_pixel)
}

/// Parses a size: bytes, or a number with a K, M, G or T suffix (powers of 1024; an optional
/// trailing `B` or `iB`), or `none` for no limit.
pub fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    if t.eq_ignore_ascii_case("none") {
        return Ok(u64::MAX);
    }
    let t = t
        .strip_suffix("iB")
        .or_else(|| t.strip_suffix('B'))
        .unwrap_or(t);
    let not_a_size = || format!("`{s}` is not a size (e.g. 512M, 16G, or none)");
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (digits, unit) = t.split_at(split);
    let v: f64 = digits
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite() && *v >= 0.0)
        .ok_or_else(not_a_size)?;
    let shift = match unit.to_ascii_uppercase().as_str() {
        "" => 0,
        "K" => 10,
        "M" => 20,
        "G" => 30,
        "T" => 40,
        _ => return Err(format!("`{s}`: unknown unit `{unit}` (use K, M, G or T)")),
    };
    Ok((v * (1u64 << shift) as f64).min(u64::MAX as f64) as u64)
}

/// A size for messages: `12.3 GiB`.
pub fn human(bytes: u64) -> String {
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// Refuses work that needs more than `max` bytes: "{what} needs about N{why}, more than the M
/// allowed: pass --max-memory ...{smaller}".
fn check_bytes(need: u64, max: u64, what: &str, why: &str, smaller: &str) -> Result<(), Failure> {
    if need <= max {
        return Ok(());
    }
    // Round the suggestion up to a whole GiB.
    let suggest = need.div_ceil(1 << 30);
    Err(Failure::input(format!(
        "{what} needs about {}{why}, more than the {} allowed: pass --max-memory {suggest}G to \
         allow it (if the machine has that much memory), or {smaller}",
        human(need),
        human(max)
    )))
}

/// Refuses an image whose buffers would take more than `max` bytes, naming the size and the
/// flag that allows more.
pub fn check_image(width: u32, height: u32, checkpointing: bool, max: u64) -> Result<(), Failure> {
    let per_pixel = RENDER_BYTES_PER_PIXEL
        + if checkpointing {
            CHECKPOINT_BYTES_PER_PIXEL
        } else {
            0
        };
    check_bytes(
        image_bytes(width, height, checkpointing),
        max,
        &format!("a {width}x{height} image"),
        &format!(" for its render buffers ({per_pixel} bytes per pixel)"),
        "render a smaller size",
    )
}

/// Bytes per triangle `penumbra bench` may hold at its peak: the mesh (positions and
/// indices, about 24) and the largest structure built over it (the kd-tree's references and
/// nodes, up to about 200), rounded up.
pub const BENCH_BYTES_PER_TRIANGLE: u64 = 256;
/// Bytes per ray of `penumbra bench`: the primary and the incoherent set (36 each) and one
/// result array (16), rounded up.
pub const BENCH_BYTES_PER_RAY: u64 = 96;

/// Refuses a `penumbra bench` whose procedural mesh and rays would take more than `max`.
pub fn check_bench(triangles: u64, rays: u64, max: u64) -> Result<(), Failure> {
    let need = triangles
        .saturating_mul(BENCH_BYTES_PER_TRIANGLE)
        .saturating_add(rays.saturating_mul(BENCH_BYTES_PER_RAY));
    check_bytes(
        need,
        max,
        &format!("a benchmark of {triangles} triangles and {rays} rays"),
        "",
        "ask for fewer --triangles or --rays",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_units() {
        assert_eq!(parse_size("4G"), Ok(4 << 30));
        assert_eq!(parse_size("512MiB"), Ok(512 << 20));
        assert_eq!(parse_size("1.5k"), Ok(1536));
        assert_eq!(parse_size("100"), Ok(100));
        assert_eq!(parse_size("2TB"), Ok(2 << 40));
        assert_eq!(parse_size("none"), Ok(u64::MAX));
        assert!(parse_size("-1G").is_err());
        assert!(parse_size("4X").unwrap_err().contains("unknown unit"));
        assert!(parse_size("G").is_err());
        assert!(parse_size("nan").is_err());
    }

    #[test]
    fn image_estimates_and_refusals() {
        assert_eq!(image_bytes(640, 480, false), 640 * 480 * 48);
        assert_eq!(image_bytes(u32::MAX, u32::MAX, true), u64::MAX);
        assert!(check_image(7680, 4320, false, parse_size(DEFAULT_MAX_MEMORY).unwrap()).is_ok());
        let e = check_image(100_000, 100_000, false, 4 << 30).unwrap_err();
        assert_eq!(e.code, crate::exit::BAD_INPUT);
        assert!(
            e.message
                .contains("a 100000x100000 image needs about 447.0 GiB"),
            "{}",
            e.message
        );
        assert!(e.message.contains("--max-memory 448G"), "{}", e.message);
        assert_eq!(human(1536), "1.5 KiB");
        let max = parse_size(DEFAULT_MAX_MEMORY).unwrap();
        assert!(check_bench(1_000_000, 1_000_000, max).is_ok());
        let e = check_bench(u64::MAX, 1, max).unwrap_err();
        assert_eq!(e.code, crate::exit::BAD_INPUT);
        assert!(e.message.contains("fewer --triangles"), "{}", e.message);
        assert!(check_bench(1000, 1 << 40, max).is_err());
    }
}
