#!/bin/bash
# The load benchmark of issue 12 (`make bench-load`): generates wavy-grid OBJs of 1M and, when
# memory allows, 10M triangles (bench/make-large-obj.py) and times `strata render` of each from
# process start to the first sample (an 8x8, 1-spp render: load + Embree build + lights; the
# image goes to the temporary directory), 5 runs.
# Prints the median wall time, the largest max RSS, and that RSS per triangle: all of it, and
# beyond the Cornell box's (the process itself, without the mesh).
#
#   bench/load-bench.sh [GRID_N...]     (default: 1000 3163, i.e. 1M and 10M triangles)
#
# BUILD names the build directory (default: build). The meshes go to a temporary directory that
# is removed at the end.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
strata="${BUILD:-build}/strata"
runs=5
[ -x "$strata" ] || { echo "load-bench: no $strata (build first: make build)" >&2; exit 1; }
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1000 3163)

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# "seconds max-rss-KiB" of one run of the command.
measure() {
  /usr/bin/time -f "%e %M" -o "$work/time" "$@" > /dev/null
  cat "$work/time"
}

# The median of the first column and the largest second column of lines "seconds KiB".
summarize() {
  sort -n | awk '{ t[NR] = $1; if ($2 > m) m = $2 } END { print t[int((NR + 1) / 2)], m }'
}

read -r base_s base_kib < <(for _ in $(seq $runs); do
  measure "$strata" render cornell-box --spp 1 --width 8 --height 8 -q -o "$work/first.exr"
done | summarize)
echo "cornell-box: first sample after ${base_s} s (median of $runs), max RSS ${base_kib} KiB"

printf '%-11s %12s %9s %14s %10s %16s\n' mesh triangles OBJ "first sample" "max RSS" "bytes/triangle"
for n in "${sizes[@]}"; do
  triangles=$((2 * n * (n / 2) + 2))  # the grid's, and the light's two
  # Room for the OBJ text, the mesh and the BVH with a wide margin (about 300 bytes a triangle).
  avail_kib=$(awk '/MemAvailable/ { print $2 }' /proc/meminfo)
  if [ $((triangles * 300 / 1024)) -gt "$avail_kib" ]; then
    echo "grid $n ($triangles triangles): skipped, only $((avail_kib / 1024)) MiB available"
    continue
  fi
  dir="$work/grid-$n"
  /usr/bin/python3 "$here/make-large-obj.py" "$dir" "$n"
  obj_mb=$(($(stat -c %s "$dir/large.obj") / 1000000))
  read -r seconds kib < <(for _ in $(seq $runs); do
    measure "$strata" render "$dir/large.json" --spp 1 --width 8 --height 8 -q -o "$work/first.exr"
  done | summarize)
  per=$(awk -v k="$kib" -v b="$base_kib" -v t="$triangles" \
    'BEGIN { printf "%.1f (%.1f beyond the box)", k * 1024 / t, (k - b) * 1024 / t }')
  printf '%-11s %12d %6d MB %12s s %6d MiB  %s\n' "grid $n" "$triangles" "$obj_mb" "$seconds" \
    $((kib / 1024)) "$per"
  rm -rf "$dir"
done
