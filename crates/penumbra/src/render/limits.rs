//! The memory a render's image buffers take, estimated and checked before they are allocated,
//! so that a huge `size` is refused with a message instead of exhausting memory. The library's
//! [`crate::render()`] checks it against [`super::RenderOptions::max_memory`]; the command
//! line checks it against `--max-memory` (with the checkpoint's buffers when it keeps one).
//! AOVs add their sums ([`aov_bytes_per_pixel`]).

use crate::aov::{AovSet, AovSums};

/// Bytes per pixel the render holds at its peak: the f64 accumulator (24) and one pass of
/// per-tile sums collected before they are added (24). The final image (12), its 8-bit copy
/// (3) and the PNG (about 3) come after the pass sums are freed, so they fit in the same peak.
pub const RENDER_BYTES_PER_PIXEL: u64 = 48;

/// Extra bytes per pixel while a checkpoint is made or read: a copy of the accumulator and
/// the file's bytes.
pub const CHECKPOINT_BYTES_PER_PIXEL: u64 = 48;

/// The default memory limit of a render's image buffers: 4 GiB, about an 8K image
/// (7680x4320, 1.5 GiB) with room to spare, well short of what a desktop has.
pub const DEFAULT_MAX_MEMORY: u64 = 4 << 30;

/// Bytes per pixel of a render's buffers, with those of a checkpoint when `checkpointing`.
pub fn bytes_per_pixel(checkpointing: bool) -> u64 {
    RENDER_BYTES_PER_PIXEL
        + if checkpointing {
            CHECKPOINT_BYTES_PER_PIXEL
        } else {
            0
        }
}

/// Bytes per pixel of the sums of the AOVs `aovs`, held twice (the accumulator's and one
/// pass of tile sums), and twice more while a checkpoint is made or read (its copy and the
/// file's bytes): f64 values and, with id AOVs, three u32 ids. The finished planes come after
/// the pass sums are freed.
pub fn aov_bytes_per_pixel(aovs: AovSet, checkpointing: bool) -> u64 {
    if aovs.is_empty() {
        return 0;
    }
    let ids = if aovs.has_ids() { 12 } else { 0 };
    let held = 8 * AovSums::values_per_pixel(aovs) as u64 + ids;
    held * if checkpointing { 4 } else { 2 }
}

/// Bytes per pixel of a render's buffers with the AOVs `aovs`.
pub fn render_bytes_per_pixel(checkpointing: bool, aovs: AovSet) -> u64 {
    bytes_per_pixel(checkpointing) + aov_bytes_per_pixel(aovs, checkpointing)
}

/// Estimated peak bytes of a render's image buffers.
pub fn image_bytes(width: u32, height: u32, checkpointing: bool) -> u64 {
    render_bytes(width, height, checkpointing, AovSet::NONE)
}

/// Estimated peak bytes of a render's image buffers with the AOVs `aovs`.
pub fn render_bytes(width: u32, height: u32, checkpointing: bool, aovs: AovSet) -> u64 {
    // At most (2^32)^2 * a few hundred < 2^73: saturate rather than wrap.
    (width as u64)
        .saturating_mul(height as u64)
        .saturating_mul(render_bytes_per_pixel(checkpointing, aovs))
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

/// Work refused because it needs more memory than allowed. It reads "{what} needs about
/// N{purpose}, more than the M allowed"; callers add how to proceed (a flag, a smaller size).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what} needs about {}{purpose}, more than the {} allowed", human(*.need), human(*.max))]
pub struct OverLimit {
    /// What would be made, e.g. `a 640x480 image`.
    pub what: String,
    /// What the memory is for, with a leading space (or empty), e.g. ` for its render buffers`.
    pub purpose: String,
    /// The bytes it needs.
    pub need: u64,
    /// The bytes allowed.
    pub max: u64,
}

impl OverLimit {
    /// The smallest whole number of GiB that allows the work: what to suggest as a limit.
    pub fn whole_gib(&self) -> u64 {
        self.need.div_ceil(1 << 30)
    }
}

/// Refuses `need` bytes over `max`; `what` and `purpose` are as in [`OverLimit`].
pub fn check(need: u64, max: u64, what: &str, purpose: &str) -> Result<(), OverLimit> {
    if need <= max {
        return Ok(());
    }
    Err(OverLimit {
        what: what.to_string(),
        purpose: purpose.to_string(),
        need,
        max,
    })
}

/// Refuses an image whose render buffers (with a checkpoint's, when `checkpointing`) would
/// take more than `max` bytes.
pub fn check_image(
    width: u32,
    height: u32,
    checkpointing: bool,
    max: u64,
) -> Result<(), OverLimit> {
    check_render(width, height, checkpointing, AovSet::NONE, max)
}

/// [`check_image`] for a render that makes the AOVs `aovs` too.
pub fn check_render(
    width: u32,
    height: u32,
    checkpointing: bool,
    aovs: AovSet,
    max: u64,
) -> Result<(), OverLimit> {
    check_buffers(width, height, checkpointing, aovs, false, max)
}

/// Bytes per pixel of adaptive sampling: the squared pass sums (24), the sample count (4), the
/// active flag and the copy a run of passes samples by (2), and the two f64 error planes of a
/// decision (16); while a checkpoint is made or read, the first three again, twice (its copy
/// and the file's bytes).
pub fn adaptive_bytes_per_pixel(checkpointing: bool) -> u64 {
    24 + 4 + 2 + 16 + if checkpointing { 2 * (24 + 4 + 1) } else { 0 }
}

/// [`check_render`] with adaptive sampling's buffers when `adaptive`.
pub fn check_buffers(
    width: u32,
    height: u32,
    checkpointing: bool,
    aovs: AovSet,
    adaptive: bool,
    max: u64,
) -> Result<(), OverLimit> {
    let mut with = Vec::new();
    if !aovs.is_empty() {
        with.push(format!("the AOVs {}", aovs.names()));
    }
    if adaptive {
        with.push("adaptive sampling".to_string());
    }
    let with = match with.is_empty() {
        true => String::new(),
        false => format!(" with {}", with.join(" and ")),
    };
    let extra = if adaptive {
        adaptive_bytes_per_pixel(checkpointing)
    } else {
        0
    };
    let per_pixel = render_bytes_per_pixel(checkpointing, aovs) + extra;
    check(
        (width as u64)
            .saturating_mul(height as u64)
            .saturating_mul(per_pixel),
        max,
        &format!("a {width}x{height} image{with}"),
        &format!(" for its render buffers ({per_pixel} bytes per pixel)"),
    )
}

/// Parses a size as `--max-memory` and `python -m penumbra --max-memory` take it: bytes, or a number with a K, M, G or T suffix (powers of 1024; an optional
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
        assert_eq!(image_bytes(640, 480, true), 640 * 480 * 96);
        assert_eq!(image_bytes(u32::MAX, u32::MAX, true), u64::MAX);
        assert!(check_image(7680, 4320, false, DEFAULT_MAX_MEMORY).is_ok());
        let e = check_image(100_000, 100_000, false, DEFAULT_MAX_MEMORY).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a 100000x100000 image needs about 447.0 GiB for its render buffers (48 bytes per \
             pixel), more than the 4.0 GiB allowed"
        );
        assert_eq!(e.whole_gib(), 448);
        let e = check_image(32, 24, true, 1024).unwrap_err();
        assert!(e.to_string().contains("(96 bytes per pixel)"), "{e}");
        // Exactly at the limit is allowed.
        assert!(check_image(32, 24, false, 32 * 24 * 48).is_ok());
        assert!(check_image(32, 24, false, 32 * 24 * 48 - 1).is_err());
        // AOVs: albedo (3 f64) and object ids (12 bytes), held twice.
        let aovs = AovSet::parse("albedo,object").unwrap();
        assert_eq!(aov_bytes_per_pixel(aovs, false), 2 * (24 + 12));
        assert_eq!(aov_bytes_per_pixel(aovs, true), 4 * (24 + 12));
        let e = check_render(32, 24, false, aovs, 32 * 24 * 48).unwrap_err();
        assert!(
            e.to_string().contains("with the AOVs albedo,object")
                && e.to_string().contains("(120 bytes per pixel)"),
            "{e}"
        );
        // Adaptive sampling: squared pass sums, counts, flags and error planes (46), its checkpoint
        // copies (58) when checkpointing.
        let e = check_buffers(32, 24, false, AovSet::NONE, true, 1024).unwrap_err();
        assert!(
            e.to_string().contains("image with adaptive sampling needs")
                && e.to_string().contains("(94 bytes per pixel)"),
            "{e}"
        );
        let e = check_buffers(32, 24, true, aovs, true, 1024).unwrap_err();
        assert!(
            e.to_string()
                .contains("with the AOVs albedo,object and adaptive sampling")
                && e.to_string()
                    .contains(&format!("({} bytes per pixel)", 96 + 144 + 104)),
            "{e}"
        );
    }

    #[test]
    fn sizes_are_shown_in_binary_units() {
        assert_eq!(human(1023), "1023 bytes");
        assert_eq!(human(1536), "1.5 KiB");
        assert_eq!(human(4 << 30), "4.0 GiB");
        assert_eq!(human(u64::MAX), "16.0 EiB");
    }
}
