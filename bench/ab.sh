#!/usr/bin/env bash
# Times two penumbra binaries on one scene, one thread each, the way docs/benchmarks.md
# measures single changes on a shared, noisy host:
#
#   bench/ab.sh paired ROUNDS SCENE OLD NEW [render args...]
#       both at once, one per core (taskset), cores swapped every round; prints each round's
#       OLD/NEW time ratio (the speed-up) and their median, min and max.
#   bench/ab.sh min ROUNDS SCENE OLD NEW [render args...]
#       alternately on core 1; prints each binary's minimum and median time and the
#       speed-up by each (interference only ever slows a run, so minima are steadiest).
#
# SCENE is rendered from its own directory (relative mesh paths resolve); the images go to
# a temporary directory. Needs two cores and taskset (util-linux).
set -euo pipefail

if [ $# -lt 5 ]; then
    sed -n '2,13p' "$0" >&2
    exit 2
fi
mode=$1 rounds=$2 scene=$3 old=$(realpath "$4") new=$(realpath "$5")
shift 5
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$(dirname "$scene")"
scene=$(basename "$scene")

# Seconds of the render from the closing line of `penumbra render` (log file $1).
seconds() {
    grep -o 'in [0-9.]* s' "$1" | tail -1 | awk '{print $2}'
}

# Runs binary $1 on core $2, its log to $3.
run() {
    taskset -c "$2" "$1" render "$scene" -o "$dir/$(basename "$3").exr" --threads 1 "${@:4}" >"$3" 2>&1
}

old_s=() new_s=()
for r in $(seq 1 "$rounds"); do
    if [ "$mode" = paired ]; then
        a=$(((r + 1) % 2)) b=$((r % 2))
        run "$old" "$a" "$dir/old.log" "$@" &
        pid=$!
        run "$new" "$b" "$dir/new.log" "$@"
        wait "$pid"
    else
        run "$old" 1 "$dir/old.log" "$@"
        run "$new" 1 "$dir/new.log" "$@"
    fi
    old_s+=("$(seconds "$dir/old.log")") new_s+=("$(seconds "$dir/new.log")")
    echo "round $r: old ${old_s[-1]} s, new ${new_s[-1]} s"
done

python3 - "$mode" "${old_s[@]}" "${new_s[@]}" <<'EOF'
import statistics, sys
mode, times = sys.argv[1], [float(x) for x in sys.argv[2:]]
n = len(times) // 2
old, new = times[:n], times[n:]
if mode == "paired":
    r = sorted(o / w for o, w in zip(old, new))
    print(f"speed-up new/old: median {statistics.median(r):.3f}, min {r[0]:.3f}, max {r[-1]:.3f}")
else:
    mo, mn = statistics.median(old), statistics.median(new)
    print(f"old: min {min(old):.3f} s, median {mo:.3f} s; new: min {min(new):.3f} s, median {mn:.3f} s")
    print(f"speed-up new/old: by minimum {min(old) / min(new):.3f}, by median {mo / mn:.3f}")
EOF
