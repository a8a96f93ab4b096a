#!/usr/bin/env bash
# Renders the course scenes (../shared/scenes/course) and the example scenes (scenes/) with
# two penumbra binaries at every SIMD level this host has, and reports any image that is not
# the same bit for bit (linear EXR, so no quantisation hides a difference):
#
#   bench/same_images.sh OLD NEW [render args...]     (default args: --spp 8)
#
# Exits 1 if any image differs. The levels that the host lacks are named, not tested.
set -euo pipefail

if [ $# -lt 2 ]; then
    sed -n '2,8p' "$0" >&2
    exit 2
fi
old=$(realpath "$1") new=$(realpath "$2")
shift 2
args=("$@")
[ ${#args[@]} -eq 0 ] && args=(--spp 8)
root=$(cd "$(dirname "$0")/.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

levels=(baseline)
grep -qw avx2 /proc/cpuinfo && levels+=(avx2)
if grep -qw avx512f /proc/cpuinfo && grep -qw avx512bw /proc/cpuinfo \
    && grep -qw avx512dq /proc/cpuinfo && grep -qw avx512vl /proc/cpuinfo; then
    levels+=(avx512)
else
    echo "same_images: this host has no AVX-512: that level is not tested"
fi

scenes=("$root"/scenes/*.test)
if [ -d "$root/../shared/scenes/course" ]; then
    scenes+=("$root"/../shared/scenes/course/hw*/*.test)
else
    echo "same_images: ../shared/scenes/course not found: course scenes not tested"
fi

differ=0 total=0
for level in "${levels[@]}"; do
    for scene in "${scenes[@]}"; do
        name=$(basename "$(dirname "$scene")")_$(basename "$scene" .test)
        for bin in old new; do
            exe=$old
            [ $bin = new ] && exe=$new
            (cd "$(dirname "$scene")" && PENUMBRA_SIMD=$level "$exe" render "$(basename "$scene")" \
                -o "$dir/$name.$bin.exr" -q "${args[@]}" >/dev/null 2>&1) || {
                echo "FAILED: $bin at $level: $scene"
                differ=1
            }
        done
        total=$((total + 1))
        if ! cmp -s "$dir/$name.old.exr" "$dir/$name.new.exr"; then
            echo "DIFFERS at $level: $scene"
            differ=1
        fi
    done
done
echo "same_images: ${#levels[@]} levels (${levels[*]}) x ${#scenes[@]} scenes: $total pairs compared, $([ $differ = 0 ] && echo 'all identical' || echo 'some differ')"
exit $differ
