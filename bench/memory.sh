#!/usr/bin/env bash
# Memory and time under load: renders the largest meshes of ../shared/models, a procedural
# mesh of 10 million triangles read from a PLY file (not instanced), and one mesh placed
# enough times to draw over 10 million triangles (instanced); also builds and traces the
# procedural mesh with `penumbra bench`. Prints, per case, the triangles stored and drawn,
# the peak resident memory, the wall time, and peak bytes per stored triangle.
#
#   bench/memory.sh                        # every case (a few minutes, about 3 GiB peak)
#   TRIANGLES=1000000 bench/memory.sh      # a smaller procedural mesh
#   SIZE="320 240" THREADS=2 bench/memory.sh
#   KEEP=/tmp/mem bench/memory.sh          # keep the scenes, images and logs
#
# Peak memory comes from GNU time (/usr/bin/time -f %M) or, where it is missing, from
# python3's getrusage(RUSAGE_CHILDREN). Results: docs/benchmarks.md, "Memory under load".
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
models=${MODELS:-$root/../shared/models}
triangles=${TRIANGLES:-10000000}
size=${SIZE:-640 480}
threads=${THREADS:-}
if [ -n "${KEEP:-}" ]; then
    work=$KEEP # scenes, images and logs stay there
    mkdir -p "$work"
else
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
fi

cd "$root"
cargo build --release --quiet -p penumbra-cli
cargo build --release --quiet -p penumbra --example procedural_ply
bin=$root/target/release/penumbra
gen=$root/target/release/examples/procedural_ply
thread_args=()
[ -n "$threads" ] && thread_args=(--threads "$threads")

# measure NAME CMD...: runs CMD with its output in $work/NAME.{stdout,stderr} and writes
# "peak_KiB wall_seconds" to $work/NAME.time.
measure() {
    local out=$work/$1
    shift
    if [ -x /usr/bin/time ]; then
        /usr/bin/time -f "%M %e" -o "$out.time" "$@" >"$out.stdout" 2>"$out.stderr"
    else
        python3 - "$out" "$@" <<'PY'
import resource, subprocess, sys, time
out = sys.argv[1]
start = time.time()
with open(out + ".stdout", "w") as o, open(out + ".stderr", "w") as e:
    rc = subprocess.call(sys.argv[2:], stdout=o, stderr=e)
kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
open(out + ".time", "w").write(f"{kib} {time.time() - start:.2f}\n")
sys.exit(rc)
PY
    fi
}

# scene NAME MESH INSTANCES: writes $work/NAME.test placing MESH INSTANCES times in a row,
# with the camera framing them (bounds from `penumbra info`).
scene() {
    local name=$1 mesh=$2 n=$3
    printf 'size 4 4\ncamera 0 0 1 0 0 0 0 1 0 45\nmesh %s\n' "$mesh" >"$work/probe.test"
    local b
    b=$("$bin" info "$work/probe.test" 2>/dev/null | sed -n 's/^bounds *//p' | tr '[],' '   ' | sed 's/ - / /')
    awk -v n="$n" -v mesh="$mesh" -v size="$size" -v b="$b" 'BEGIN {
        split(b, v, " ")
        cx = (v[1] + v[4]) / 2; cy = (v[2] + v[5]) / 2; cz = (v[3] + v[6]) / 2
        dx = v[4] - v[1]; dy = v[5] - v[2]; dz = v[6] - v[3]
        r = sqrt(dx * dx + dy * dy + dz * dz) / 2
        step = 2.2 * r; cols = int(sqrt(n) + 0.999)
        # Instances on a cols x cols grid in the x-y plane, centred.
        w = (cols - 1) * step; R = (n > 1 ? w / 2 * 1.42 + r : r)
        # Structures built up front, in parallel (a lazy build inside the render would be
        # timed as rendering).
        printf "size %s\nmaxdepth 1\noutput out.png\nlazybuild off\n", size
        printf "camera %g %g %g %g %g %g 0 1 0 45\n", cx, cy + 0.3 * R, cz + 2.6 * R, cx, cy, cz
        printf "point %g %g %g 0.8 0.8 0.8\ndirectional 0.3 1 0.5 0.4 0.4 0.4\n", cx, cy + R, cz + 3 * R
        printf "ambient 0.1 0.1 0.1\ndiffuse 0.6 0.6 0.6\n"
        for (i = 0; i < n; i++) {
            x = (i % cols) * step - w / 2; y = int(i / cols) * step - w / 2
            printf "pushTransform\ntranslate %g %g 0\nmesh %s\npopTransform\n", x, y, mesh
        }
    }' >"$work/$name.test"
}

printf '%-34s %11s %11s %9s %8s %8s %8s %9s\n' case stored drawn "peak MiB" "wall s" "load s" "render s" "B/tri"
report() {
    local name=$1 label=$2
    local kib wall stored drawn render load
    read -r kib wall <"$work/$name.time"
    stored=$("$bin" info "$work/$name.test" 2>/dev/null | sed -n 's/^primitives *\([0-9]*\) triangles stored (\([0-9]*\) drawn.*/\1/p')
    drawn=$("$bin" info "$work/$name.test" 2>/dev/null | sed -n 's/^primitives *\([0-9]*\) triangles stored (\([0-9]*\) drawn.*/\2/p')
    render=$(sed -n 's/^rendered .* in \([0-9.]*\) s (load \([0-9.]*\) s).*/\1/p' "$work/$name.stderr")
    load=$(sed -n 's/^rendered .* in \([0-9.]*\) s (load \([0-9.]*\) s).*/\2/p' "$work/$name.stderr")
    awk -v l="$label" -v s="$stored" -v d="$drawn" -v k="$kib" -v w="$wall" -v r="$render" -v ld="$load" 'BEGIN {
        printf "%-34s %11d %11d %9.1f %8.2f %8s %8s %9.1f\n", l, s, d, k / 1024, w, ld, r, k * 1024 / s }'
}

render_case() {
    local name=$1 label=$2
    if ! measure "$name" "$bin" render "$work/$name.test" -o "$work/$name.png" "${thread_args[@]}"; then
        echo "$label: render failed:" >&2
        cat "$work/$name.stderr" >&2
        return 1
    fi
    report "$name" "$label"
}

for rel in conference/conference.obj armadillo/armadillo.ply sports-car/sportsCar.obj \
    sibenik/sibenik.obj bunny/bunny.obj sponza/sponza.obj; do
    if [ ! -f "$models/$rel" ]; then
        echo "skipped: $models/$rel not found" >&2
        continue
    fi
    name=$(basename "$rel" | tr . _)
    scene "$name" "$models/$rel" 1
    render_case "$name" "$rel"
done

# Not instanced: the procedural mesh, written to a PLY file and read like any mesh.
"$gen" "$triangles" "$work/procedural.ply" >/dev/null
scene procedural "$work/procedural.ply" 1
render_case procedural "procedural (PLY, not instanced)"

# Instanced: the armadillo (or the procedural mesh) placed until over 10 million drawn.
base=$models/armadillo/armadillo.ply
[ -f "$base" ] || { "$gen" 350000 "$work/base.ply" >/dev/null; base=$work/base.ply; }
scene probe_base "$base" 1
per=$("$bin" info "$work/probe_base.test" 2>/dev/null | sed -n 's/^primitives *\([0-9]*\) triangles.*/\1/p')
copies=$(((10000000 + per - 1) / per))
scene instanced "$base" "$copies"
render_case instanced "$(basename "$base") x $copies (instanced)"

# The acceleration structure alone: build and 100,000 rays per query with `penumbra bench`.
measure bench "$bin" bench --triangles "$triangles" --accel bvh --rays 100000 "${thread_args[@]}"
read -r kib wall <"$work/bench.time"
awk -v k="$kib" -v w="$wall" -v t="$triangles" 'BEGIN {
    printf "%-34s %11d %11d %9.1f %8.2f %8s %8s %9.1f\n", "penumbra bench (build + rays)", t, t, k / 1024, w, "-", "-", k * 1024 / t }'
sed -n 's/^bvh *\([0-9.]*\) *\([0-9.]*\).*/  bench: BVH build \1 s, \2 bytes per triangle (structure only)/p' "$work/bench.stdout"
echo "machine: $(nproc) cores, $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1), $(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo)"
