#!/usr/bin/env bash
# Runs every test: the Rust workspace (cargo test), then the Python package built into a local
# virtual environment (.venv) and its pytest suite, Dask tests included (real local clusters
# on 127.0.0.1, dashboard off). This is the README's "Run every test" command; CI runs it.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo test --workspace

# The virtual environment: created once, its pinned tools installed (a no-op once satisfied).
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
# shellcheck disable=SC1091
source .venv/bin/activate
python -m pip install --quiet --disable-pip-version-check -r requirements-dev.txt

# The package, built by maturin through pip as `pip install .` does, but with cargo's dev
# profile (the one `cargo test` just built, so little is compiled again) and the tools above.
MATURIN_PEP517_ARGS="--profile dev" \
    python -m pip install --quiet --disable-pip-version-check --no-build-isolation --no-deps --force-reinstall .

# pytest's settings (test paths, time limit per test) are in pyproject.toml.
set +e
python -m pytest -q -p no:cacheprovider
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
    echo "scripts/test.sh: pytest collected no tests" >&2
    exit 1
fi
exit "$rc"
