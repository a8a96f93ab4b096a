#!/usr/bin/env bash
# Checks that maturin's build of the Python extension alone (`cargo rustc` on
# crates/penumbra-py) resolves every shared dependency with the features that
# `cargo test --workspace` resolves, so that it reuses the workspace's compiled library instead
# of compiling it again. A difference names the package and both feature sets; the fix is an
# entry in crates/workspace-hack/Cargo.toml. pyo3's chain differs on purpose (maturin's
# `extension-module`). Features are not all: a crate that the workspace links into code and
# proc-macros alike is built once, with the code's profile (see unicode-ident in that file), and
# no feature list shows that; `cargo build --message-format=json` file names do.
set -euo pipefail
cd "$(dirname "$0")/.."

tree() {
    cargo tree --quiet "$@" -e normal,build -f '{p} [{f}]' --prefix none --no-dedupe
}
python3 - <(tree --workspace -e dev) <(tree -p penumbra-py --features extension-module) <<'PY'
import sys

def features(path):
    found = {}
    for line in open(path):
        line = line.strip().replace(" (*)", "")
        if line:
            name, _, rest = line.partition(" [")
            found.setdefault(name, set()).add(rest.rstrip("]"))
    return found

workspace, python = features(sys.argv[1]), features(sys.argv[2])
expected = ("penumbra-py ", "pyo3 ", "pyo3-ffi ", "pyo3-build-config ")
differ = [
    (name, workspace[name], sets)
    for name, sets in sorted(python.items())
    if name in workspace and workspace[name] != sets and not name.startswith(expected)
]
for name, ws, py in differ:
    print(f"{name}: workspace {sorted(ws)}, penumbra-py alone {sorted(py)}")
if differ:
    print(f"check-feature-union: {len(differ)} packages differ; add them to crates/workspace-hack/Cargo.toml")
    sys.exit(1)
print("check-feature-union: penumbra-py alone resolves the workspace's features")
PY
