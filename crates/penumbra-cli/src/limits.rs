//! Resource limits checked before work starts (see `docs/robustness.md`).

use crate::Failure;
use penumbra::aov::AovSet;
use penumbra::render::limits::{self as library, OverLimit};

pub use library::{human, image_bytes, parse_size, RENDER_BYTES_PER_PIXEL};

/// The default of `--max-memory`: the library's default limit, as the flag spells it.
pub const DEFAULT_MAX_MEMORY: &str = "4G";

/// The refusal of work over `--max-memory`: "{what} needs about N{purpose}, more than the M
/// allowed: pass --max-memory ... to allow it ..., or {smaller}".
fn refusal(over: OverLimit, smaller: &str) -> String {
    format!(
        "{over}: pass --max-memory {}G to allow it (if the machine has that much memory), or \
         {smaller}",
        over.whole_gib()
    )
}

/// Refuses an image whose buffers (with those of the AOVs `aovs` and, when `adaptive`, of
/// adaptive sampling) would take more than `max`
/// bytes, naming the size and the flag that allows more. `size_at` is the scene file and the
/// line of its `size` command, which the message then starts with.
pub fn check_image(
    width: u32,
    height: u32,
    checkpointing: bool,
    aovs: AovSet,
    adaptive: bool,
    max: u64,
    size_at: Option<(&str, usize)>,
) -> Result<(), Failure> {
    library::check_buffers(width, height, checkpointing, aovs, adaptive, max).map_err(|over| {
        let place = size_at
            .map(|(file, line)| format!("{file}:{line}: size: "))
            .unwrap_or_default();
        Failure::input(format!("{place}{}", refusal(over, "render a smaller size")))
    })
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
    let what = format!("a benchmark of {triangles} triangles and {rays} rays");
    library::check(need, max, &what, "")
        .map_err(|over| Failure::input(refusal(over, "ask for fewer --triangles or --rays")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flag_default_is_the_library_default() {
        assert_eq!(
            parse_size(DEFAULT_MAX_MEMORY),
            Ok(library::DEFAULT_MAX_MEMORY)
        );
    }

    #[test]
    fn image_and_bench_refusals() {
        let max = parse_size(DEFAULT_MAX_MEMORY).unwrap();
        assert!(check_image(7680, 4320, false, AovSet::NONE, false, max, None).is_ok());
        let e =
            check_image(100_000, 100_000, false, AovSet::NONE, false, 4 << 30, None).unwrap_err();
        assert_eq!(e.code, crate::exit::BAD_INPUT);
        assert_eq!(
            e.message,
            "a 100000x100000 image needs about 447.0 GiB for its render buffers (48 bytes per \
             pixel), more than the 4.0 GiB allowed: pass --max-memory 448G to allow it (if the \
             machine has that much memory), or render a smaller size"
        );
        let e = check_image(
            100_000,
            100_000,
            true,
            AovSet::NONE,
            false,
            4 << 30,
            Some(("s.test", 3)),
        )
        .unwrap_err();
        assert!(
            e.message
                .starts_with("s.test:3: size: a 100000x100000 image needs about 894.1 GiB"),
            "{}",
            e.message
        );
        assert!(e.message.contains("--max-memory 895G"), "{}", e.message);
        assert!(check_bench(1_000_000, 1_000_000, max).is_ok());
        let e = check_bench(u64::MAX, 1, max).unwrap_err();
        assert_eq!(e.code, crate::exit::BAD_INPUT);
        assert!(e.message.contains("fewer --triangles"), "{}", e.message);
        assert!(check_bench(1000, 1 << 40, max).is_err());
    }
}
