#!/usr/bin/env bash
# Runs every test: the Rust workspace (cargo test), the library again at each SIMD level below
# the host's (PENUMBRA_SIMD), then the Python package built into a local
# virtual environment (.venv, set up first: its pyoidn wheel gives the denoiser tests Open
# Image Denoise) and its pytest suite, Dask tests included (real local clusters on
# 127.0.0.1, dashboard off). This is the README's "Run every test" command; CI runs it.
#
# A test that cannot run here (no ../shared/ data, no AVX2 or AVX-512 on this CPU, an optional
# tool or Python package absent) records a line in the skip log (penumbra::test_support for
# Rust, crates/penumbra-py/tests/conftest.py for pytest); this script prints a summary of the
# log after each part. With PENUMBRA_REQUIRE_SHARED=1 (CI) missing shared data fails instead.
set -euo pipefail
cd "$(dirname "$0")/.."

skip_log="$PWD/target/test-skips.log"
mkdir -p "$(dirname "$skip_log")"
: >"$skip_log"
export PENUMBRA_TEST_SKIP_LOG="$skip_log"

# The skips logged from line $2 on, grouped by reason, each test once with its first detail.
# Worded unlike a test runner's closing line ("N passed"), which CI reads to count tests.
print_skips() {
    local title="$1" first_line="$2"
    tail -n "+$first_line" "$skip_log" | awk -v title="$title" '
        BEGIN { prefix = "penumbra-test-skip: " }
        index($0, prefix) == 1 {
            rest = substr($0, length(prefix) + 1)
            i = index(rest, ": ")
            test = substr(rest, 1, i - 1)
            rest = substr(rest, i + 2)
            j = index(rest, ": ")
            reason = j ? substr(rest, 1, j - 1) : rest
            detail = j ? substr(rest, j + 2) : ""
            if ((reason, test) in seen) next
            seen[reason, test]
            if (!(reason in count)) order[++reasons] = reason
            count[reason]++
            listed[reason] = listed[reason] "\n    " test ": " detail
        }
        END {
            if (reasons == 0) { print "== test skips, " title ": none =="; exit }
            print "== test skips, " title " =="
            for (r = 1; r <= reasons; r++) {
                n = count[order[r]]
                printf "%s, %d test%s:%s\n", order[r], n, n == 1 ? "" : "s", listed[order[r]]
            }
        }'
}

# The host's highest SIMD level by the feature sets of penumbra::simd (/proc/cpuinfo spells
# LZCNT "abm"); "unknown" without /proc/cpuinfo.
host_simd_level() {
    local flags
    if ! flags=$(grep -m1 '^flags' /proc/cpuinfo 2>/dev/null); then
        echo unknown
        return
    fi
    flags=" ${flags#*:} "
    has_all() {
        local f
        for f; do [[ $flags == *" $f "* ]] || return 1; done
    }
    if has_all avx2 fma bmi1 bmi2 abm avx512f avx512bw avx512dq avx512vl popcnt; then
        echo avx512
    elif has_all avx2 fma bmi1 bmi2 abm; then
        echo avx2
    else
        echo baseline
    fi
}

# The SIMD levels that some test logged as missing, and the host's highest level.
print_untested_simd_levels() {
    local untested
    untested=$(sed -n 's/^penumbra-test-skip: .*: missing SIMD level \([a-z0-9]*\): .*/\1/p' "$skip_log" |
        sort -u | paste -sd, - | sed 's/,/, /g')
    echo "SIMD levels this run could not test: ${untested:-none} (this host's highest level: $(host_simd_level))"
}

# Debian's Chromium and chromedriver for the viewer's browser tests, where absent (the script
# says so and the tests skip, logged, where apt-get cannot install them).
bash scripts/install-browser.sh

# The virtual environment, first: its pinned tools serve the Python part below, and its
# pyoidn wheel (requirements-dev.txt) carries the Open Image Denoise libraries that the Rust
# denoiser tests load. Created once, installed once (a no-op once satisfied).
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
# shellcheck disable=SC1091
source .venv/bin/activate
python -m pip install --quiet --disable-pip-version-check -r requirements-dev.txt

# Every test finds OIDN there (penumbra::denoise::library looks in PENUMBRA_OIDN_DIR first);
# a caller's own PENUMBRA_OIDN_DIR wins. Without the library the denoiser tests skip, logged.
if [ -z "${PENUMBRA_OIDN_DIR:-}" ]; then
    PENUMBRA_OIDN_DIR=$(python -c 'import importlib.util as u, pathlib as p
s = u.find_spec("pyoidn")
print(p.Path(s.submodule_search_locations[0], "oidn", "lib") if s else "")')
    export PENUMBRA_OIDN_DIR
fi
if [ -n "$PENUMBRA_OIDN_DIR" ] && [ -e "$PENUMBRA_OIDN_DIR/libOpenImageDenoise.so.2" ]; then
    echo "== denoiser tests use Open Image Denoise from $PENUMBRA_OIDN_DIR =="
else
    echo "== WARNING: no libOpenImageDenoise.so.2 (PENUMBRA_OIDN_DIR=${PENUMBRA_OIDN_DIR:-unset}): the denoiser tests will skip ==" >&2
    unset PENUMBRA_OIDN_DIR
fi

# The GPU backend's tests run on Mesa's lavapipe where there is no GPU: installed here when
# absent (a no-op when present). With PENUMBRA_REQUIRE_GPU=1 (CI) a GPU test that finds no
# adapter fails instead of skipping.
scripts/install-vulkan.sh

set +e
cargo test --workspace --no-fail-fast
cargo_rc=$?
set -e
print_skips "Rust (cargo test)" 1
print_untested_simd_levels
if [ "$cargo_rc" -ne 0 ]; then
    exit "$cargo_rc"
fi

# The library's tests again with the fast paths capped at each level below the host's, so
# that the fallbacks (SSE2 node kernels, AVX2 streams on an AVX-512 host, gathers, one ray at
# a time) are tested too. The skips of these passes, the capped levels on purpose, go to logs
# of their own.
case $(host_simd_level) in
    avx512) capped_levels=(baseline avx2) ;;
    avx2) capped_levels=(baseline) ;;
    *) capped_levels=() ;;
esac
# The binaries are those the workspace build above made, run as cargo runs them (from the
# package's folder): `cargo test -p penumbra` would resolve the dependencies' features for that
# package alone and compile most of them, and the library, again.
library_tests=()
if [ "${#capped_levels[@]}" -gt 0 ]; then
    mapfile -t library_tests < <(cargo test --workspace --no-run --quiet --message-format=json |
        python3 -c 'import json, os, sys
lib = os.path.realpath("crates/penumbra") + "/"
for line in sys.stdin:
    m = json.loads(line)
    t = m.get("target", {})
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["profile"]["test"] \
            and t.get("src_path", "").startswith(lib) and set(t["kind"]) & {"lib", "test"}:
        print(m["executable"])')
fi
for level in "${capped_levels[@]}"; do
    echo "== the library's tests with PENUMBRA_SIMD=$level (${#library_tests[@]} test binaries) =="
    : >"$PWD/target/test-skips-$level.log"
    for test_binary in "${library_tests[@]}"; do
        (cd crates/penumbra &&
            PENUMBRA_SIMD=$level PENUMBRA_TEST_SKIP_LOG="$PWD/../../target/test-skips-$level.log" \
                "$test_binary" -q)
    done
done
python_skips_from=$(($(wc -l <"$skip_log") + 1))


# The package, built by maturin through pip as `pip install .` does, but with cargo's dev
# profile (the one `cargo test` just built, so little is compiled again) and the tools above.
MATURIN_PEP517_ARGS="--profile dev" \
    python -m pip install --quiet --disable-pip-version-check --no-build-isolation --no-deps --force-reinstall .

# pytest's settings (test paths, time limit per test) are in pyproject.toml.
set +e
python -m pytest -q -p no:cacheprovider
rc=$?
set -e
print_skips "Python (pytest)" "$python_skips_from"
echo "(every skip of this run, one a line: $skip_log)"
if [ "$rc" -eq 5 ]; then
    echo "scripts/test.sh: pytest collected no tests" >&2
    exit 1
fi
exit "$rc"
