//! For tests only: how a test that cannot run here says so.
//!
//! A test that lacks its data (the `../shared/` folder beside the repository) or its SIMD
//! level returns early. Returning early alone would pass unseen, so it calls [`skip`] first
//! (or checks through [`shared_path`] or [`simd_level_runs`], which skip where they fail): one
//! line on stderr in a fixed form, the same line appended to the file that
//! `PENUMBRA_TEST_SKIP_LOG` names (`scripts/test.sh` summarises that file), and, for missing
//! shared data under `PENUMBRA_REQUIRE_SHARED=1` (CI, where the data is always present), a
//! panic instead of a skip.
//!
//! Public so that the integration tests and the other crates' tests can call it; not part of
//! the library's API.

use crate::simd::Level;
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Names the file that every skip line is appended to, when set.
pub const SKIP_LOG_ENV: &str = "PENUMBRA_TEST_SKIP_LOG";
/// Set to `1`, a skip for want of shared data fails its test instead.
pub const REQUIRE_SHARED_ENV: &str = "PENUMBRA_REQUIRE_SHARED";
/// Set to `1`, a skip for want of a GPU adapter fails its test instead (CI, where lavapipe is
/// installed: the GPU tests must run there).
pub const REQUIRE_GPU_ENV: &str = "PENUMBRA_REQUIRE_GPU";
/// Starts every skip line, on stderr and in the log.
pub const LINE_PREFIX: &str = "penumbra-test-skip";

/// Why a test (or part of one) did not run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkipReason {
    /// A file or folder under `../shared/` is absent.
    SharedDataMissing,
    /// The SIMD level of the code under test does not run here (see [`simd_level_runs`]).
    SimdLevelMissing(Level),
    /// A program or library outside the repository that the test needs is absent.
    ToolMissing,
    /// No GPU adapter (not even lavapipe) is found.
    GpuMissing,
}

impl fmt::Display for SkipReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SkipReason::SharedDataMissing => f.write_str("missing shared data"),
            SkipReason::SimdLevelMissing(level) => write!(f, "missing SIMD level {level}"),
            SkipReason::ToolMissing => f.write_str("missing optional tool"),
            SkipReason::GpuMissing => f.write_str("missing GPU adapter"),
        }
    }
}

impl From<Level> for SkipReason {
    fn from(level: Level) -> Self {
        SkipReason::SimdLevelMissing(level)
    }
}

/// What a skip does besides printing its line: the settings, read once from the environment
/// by [`SkipSettings::from_env`] and passed in so that the logic can be tested without it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SkipSettings {
    /// The file each skip line is appended to (`PENUMBRA_TEST_SKIP_LOG`).
    pub log: Option<PathBuf>,
    /// Whether missing shared data fails the test (`PENUMBRA_REQUIRE_SHARED=1`).
    pub require_shared: bool,
    /// Whether a missing GPU adapter fails the test (`PENUMBRA_REQUIRE_GPU=1`).
    pub require_gpu: bool,
}

impl SkipSettings {
    /// The settings the environment gives: an empty log name counts as unset.
    pub fn from_env() -> Self {
        SkipSettings {
            log: std::env::var_os(SKIP_LOG_ENV)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from),
            require_shared: std::env::var(REQUIRE_SHARED_ENV).is_ok_and(|v| v == "1"),
            require_gpu: std::env::var(REQUIRE_GPU_ENV).is_ok_and(|v| v == "1"),
        }
    }
}

/// The skip line, without its newline: `penumbra-test-skip: <test>: <reason>: <detail>`.
/// Line breaks inside the parts become spaces, so that each skip is one line of the log.
pub fn skip_line(test: &str, reason: SkipReason, detail: &str) -> String {
    let one_line = |s: &str| s.replace(['\n', '\r'], " ");
    format!(
        "{LINE_PREFIX}: {}: {reason}: {}",
        one_line(test),
        one_line(detail)
    )
}

/// Records that the current test skips (all or part of its work) for `reason` (a bare
/// [`Level`] stands for [`SkipReason::SimdLevelMissing`]); `detail` says what is missing.
/// Panics instead, failing the test, for missing shared data when that is required. The test
/// then returns (or moves on) by itself.
pub fn skip(reason: impl Into<SkipReason>, detail: &str) {
    skip_with(
        &SkipSettings::from_env(),
        &current_test(),
        reason.into(),
        detail,
    );
}

/// [`skip`] under the given settings, naming `test`.
///
/// The log line is written with a single append, so that skips from parallel test threads and
/// processes never interleave. Panics where the log cannot be written: the skip would go unseen.
pub fn skip_with(settings: &SkipSettings, test: &str, reason: SkipReason, detail: &str) {
    if reason == SkipReason::SharedDataMissing && settings.require_shared {
        panic!(
            "{test}: {detail}: the shared data is required here ({REQUIRE_SHARED_ENV}=1); \
             put the shared/ folder beside the repository"
        );
    }
    if reason == SkipReason::GpuMissing && settings.require_gpu {
        panic!(
            "{test}: {detail}: a GPU adapter is required here ({REQUIRE_GPU_ENV}=1); \
             install one (scripts/install-vulkan.sh installs lavapipe)"
        );
    }
    let line = skip_line(test, reason, detail);
    eprintln!("{line}");
    if let Some(log) = &settings.log {
        let appended = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(log)
            .and_then(|mut f| f.write_all(format!("{line}\n").as_bytes()));
        if let Err(e) = appended {
            panic!(
                "{line}: cannot append to the skip log {}: {e}",
                log.display()
            );
        }
    }
}

/// Whether code for `level` runs in this process ([`crate::simd::level`] reaches it): where it
/// does not, a [`skip`] for want of it, saying why (this CPU lacks the level, or
/// `PENUMBRA_SIMD` caps the run below it), and `false`.
pub fn simd_level_runs(level: Level) -> bool {
    let running = crate::simd::level();
    if running >= level {
        return true;
    }
    skip(level, &simd_detail(level, crate::simd::detected(), running));
    false
}

/// Why `level`, above the `running` one, does not run, the CPU's own level being `detected`.
fn simd_detail(level: Level, detected: Level, running: Level) -> String {
    if level > detected {
        format!("this CPU's highest SIMD level is {detected}")
    } else {
        format!("PENUMBRA_SIMD caps this run at {running} (this CPU has {detected})")
    }
}

/// `<manifest_dir>/../../../shared/<rel>`, the shared data beside the repository as seen from
/// a crate's folder (pass `env!("CARGO_MANIFEST_DIR")`), when it exists; otherwise `None`
/// after a [`skip`] for missing shared data (a panic where that is required).
pub fn shared_path(manifest_dir: &str, rel: &str) -> Option<PathBuf> {
    shared_path_with(
        &SkipSettings::from_env(),
        &current_test(),
        manifest_dir,
        rel,
    )
}

/// [`shared_path`] under the given settings, naming `test` in the skip.
pub fn shared_path_with(
    settings: &SkipSettings,
    test: &str,
    manifest_dir: &str,
    rel: &str,
) -> Option<PathBuf> {
    let path = Path::new(manifest_dir).join("../../../shared").join(rel);
    if path.exists() {
        return Some(path);
    }
    let detail = format!("{} not found", path.display());
    skip_with(settings, test, SkipReason::SharedDataMissing, &detail);
    None
}

/// The running test as `<test binary>::<test path>`, e.g. `course_scenes::every_scene_renders`.
///
/// The test harness runs each test on a thread named after it; the binary's name (less
/// cargo's hash) tells apart tests of the same name in different binaries. Outside a test
/// thread (a benchmark's `main`) the binary's name alone.
pub fn current_test() -> String {
    let binary = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .map(|stem| match stem.rsplit_once('-') {
            Some((name, hash)) if hash.chars().all(|c| c.is_ascii_hexdigit()) => name.to_string(),
            _ => stem,
        })
        .unwrap_or_else(|| "unknown".to_string());
    match std::thread::current().name() {
        Some(thread) if thread != "main" => format!("{binary}::{thread}"),
        _ => binary,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::panic::{catch_unwind, AssertUnwindSafe};

    /// A fresh, empty log file of this test's own (tests run in parallel).
    fn scratch_log(name: &str) -> PathBuf {
        let path = std::env::temp_dir().join(format!(
            "penumbra-test-support-{}-{name}.log",
            std::process::id()
        ));
        let _ = std::fs::remove_file(&path);
        path
    }

    fn logging_to(log: &Path, require_shared: bool) -> SkipSettings {
        SkipSettings {
            log: Some(log.to_path_buf()),
            require_shared,
            require_gpu: false,
        }
    }

    #[test]
    fn the_line_names_test_reason_and_detail_on_one_line() {
        assert_eq!(
            skip_line("t::a", SkipReason::SharedDataMissing, "x not found"),
            "penumbra-test-skip: t::a: missing shared data: x not found"
        );
        assert_eq!(
            skip_line(
                "t::b",
                SkipReason::SimdLevelMissing(Level::Avx512),
                "no AVX-512\non this CPU"
            ),
            "penumbra-test-skip: t::b: missing SIMD level avx512: no AVX-512 on this CPU"
        );
        assert_eq!(
            skip_line("t::c", SkipReason::ToolMissing, "no git"),
            "penumbra-test-skip: t::c: missing optional tool: no git"
        );
    }

    #[test]
    fn skips_append_one_line_each_to_the_log() {
        let log = scratch_log("append");
        let settings = logging_to(&log, false);
        skip_with(&settings, "t::a", SkipReason::SharedDataMissing, "a");
        let avx2 = SkipReason::SimdLevelMissing(Level::Avx2);
        skip_with(&settings, "t::b", avx2, "b");
        let text = std::fs::read_to_string(&log).unwrap();
        std::fs::remove_file(&log).unwrap();
        assert_eq!(
            text,
            "penumbra-test-skip: t::a: missing shared data: a\n\
             penumbra-test-skip: t::b: missing SIMD level avx2: b\n"
        );
    }

    #[test]
    fn missing_shared_data_fails_when_required_and_logs_nothing() {
        let log = scratch_log("required");
        let settings = logging_to(&log, true);
        let failed = catch_unwind(AssertUnwindSafe(|| {
            skip_with(
                &settings,
                "t::a",
                SkipReason::SharedDataMissing,
                "x not found",
            )
        }));
        let message = *failed.unwrap_err().downcast::<String>().unwrap();
        assert!(message.starts_with("t::a: x not found: the shared data is required"));
        assert!(!log.exists(), "a failure is not recorded as a skip");
    }

    #[test]
    fn a_missing_gpu_is_a_skip_or_when_required_a_failure() {
        let log = scratch_log("gpu");
        let mut settings = logging_to(&log, true);
        skip_with(&settings, "t::a", SkipReason::GpuMissing, "no adapter");
        let lines = std::fs::read_to_string(&log).unwrap();
        std::fs::remove_file(&log).unwrap();
        assert_eq!(
            lines,
            "penumbra-test-skip: t::a: missing GPU adapter: no adapter\n"
        );
        settings.require_gpu = true;
        let failed = catch_unwind(AssertUnwindSafe(|| {
            skip_with(&settings, "t::a", SkipReason::GpuMissing, "no adapter")
        }));
        let message = *failed.unwrap_err().downcast::<String>().unwrap();
        assert!(message.contains("PENUMBRA_REQUIRE_GPU=1"), "{message}");
        assert!(!log.exists(), "a failure is not recorded as a skip");
    }

    #[test]
    fn other_reasons_stay_skips_when_shared_data_is_required() {
        let log = scratch_log("other-reasons");
        let settings = logging_to(&log, true);
        skip_with(&settings, "t::a", SkipReason::ToolMissing, "no git");
        let baseline = SkipReason::SimdLevelMissing(Level::Baseline);
        skip_with(&settings, "t::b", baseline, "b");
        let lines = std::fs::read_to_string(&log).unwrap().lines().count();
        std::fs::remove_file(&log).unwrap();
        assert_eq!(lines, 2);
    }

    #[test]
    fn a_simd_skip_says_whether_the_cpu_or_the_variable_stops_the_level() {
        assert_eq!(
            simd_detail(Level::Avx512, Level::Avx2, Level::Baseline),
            "this CPU's highest SIMD level is avx2"
        );
        assert_eq!(
            simd_detail(Level::Avx2, Level::Avx512, Level::Baseline),
            "PENUMBRA_SIMD caps this run at baseline (this CPU has avx512)"
        );
    }

    #[test]
    fn the_running_level_and_those_below_it_run() {
        for level in Level::ALL
            .into_iter()
            .filter(|&l| l <= crate::simd::level())
        {
            assert!(simd_level_runs(level), "{level}");
        }
    }

    #[test]
    fn without_a_log_a_skip_only_prints() {
        skip_with(
            &SkipSettings::default(),
            "t::a",
            SkipReason::SharedDataMissing,
            "x not found",
        );
    }

    #[test]
    fn a_missing_shared_folder_is_a_skip_or_when_required_a_failure() {
        let log = scratch_log("missing-folder");
        let nowhere = "/nonexistent/penumbra/crates/penumbra";
        let found = shared_path_with(&logging_to(&log, false), "t::a", nowhere, "models");
        assert_eq!(found, None);
        let text = std::fs::read_to_string(&log).unwrap();
        std::fs::remove_file(&log).unwrap();
        assert_eq!(
            text,
            "penumbra-test-skip: t::a: missing shared data: \
             /nonexistent/penumbra/crates/penumbra/../../../shared/models not found\n"
        );
        let required =
            catch_unwind(|| shared_path_with(&logging_to(&log, true), "t::a", nowhere, "models"));
        assert!(required.is_err());
        assert!(!log.exists());
    }

    #[test]
    fn an_existing_shared_path_is_returned_without_a_skip() {
        // A scratch repository with `shared/` beside it, laid out as the real one is.
        let root = std::env::temp_dir().join(format!(
            "penumbra-test-support-{}-layout",
            std::process::id()
        ));
        let manifest = root.join("repo/crates/penumbra");
        std::fs::create_dir_all(&manifest).unwrap();
        std::fs::create_dir_all(root.join("shared/models")).unwrap();
        let log = scratch_log("existing");
        let found = shared_path_with(
            &logging_to(&log, true),
            "t::a",
            manifest.to_str().unwrap(),
            "models",
        );
        std::fs::remove_dir_all(&root).unwrap();
        assert!(found.is_some_and(|p| p.ends_with("shared/models")));
        assert!(!log.exists());
    }

    #[test]
    fn the_current_test_is_named_by_binary_and_path() {
        assert_eq!(
            current_test(),
            "penumbra::test_support::tests::the_current_test_is_named_by_binary_and_path"
        );
    }
}
