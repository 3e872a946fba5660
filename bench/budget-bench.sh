#!/bin/bash
# Issue 23's budget table (`make bench-budget`): is `--time-budget B` kept? `strata render
# cornell-box --time-budget B` at 128² and 512² for B = 1, 4, 20 s, timed from process start to
# exit (the image written), the median of RUNS runs (default 3), with the render's own seconds and
# the spp reached from --stats. Then start-up (`strata scenes`: the process alone) and the first
# sample (an 8x8 1-spp render: load, Embree build, one sample a pixel, the EXR), medians of 9.
#
# BUILD names the build directory (default build). BEFORE=path/to/strata measures that binary too
# (e.g. one built from main), interleaved run by run so that the machine's drift hits both alike.
set -euo pipefail

strata="${BUILD:-build}/strata"
runs="${RUNS:-3}"
[ -x "$strata" ] || { echo "budget-bench: no $strata (build first: make build)" >&2; exit 1; }
binaries=("$strata")
[ -n "${BEFORE:-}" ] && binaries+=("$BEFORE")

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Wall seconds of one run of the command.
wall() {
  local start end
  start=$(date +%s.%N)
  "$@" > /dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f\n", b - a }'
}

median() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }

echo "| binary | film | budget (s) | wall (s), median of $runs | over the budget | render_seconds | spp reached |"
echo "|---|---|---|---|---|---|---|"
for size in 128 512; do
  for budget in 1 4 20; do
    for i in "${!binaries[@]}"; do : > "$work/$i-$size-$budget"; done
    for _ in $(seq "$runs"); do
      for i in "${!binaries[@]}"; do
        bin="${binaries[$i]}"
        key="$work/$i-$size-$budget"
        w=$(wall "$bin" render cornell-box --width "$size" --height "$size" --time-budget "$budget" \
          --quiet -o "$work/b.exr" --stats "$work/b.json")
        read -r seconds spp < <(python3 -c 'import json, sys; j = json.load(open(sys.argv[1]));
print(j["render_seconds"], j["spp"])' "$work/b.json")
        echo "$w $seconds $spp" >> "$key"
      done
    done
    for i in "${!binaries[@]}"; do
      bin="${binaries[$i]}"
      key="$work/$i-$size-$budget"
      w=$(cut -d' ' -f1 "$key" | median)
      s=$(cut -d' ' -f2 "$key" | median)
      p=$(cut -d' ' -f3 "$key" | median)
      over=$(awk -v w="$w" -v b="$budget" 'BEGIN { printf "%+.1f %%", 100 * (w - b) / b }')
      echo "| $bin | ${size}² | $budget | $w | $over | $s | $p |"
    done
  done
done

echo
echo "| binary | start-up (s), median of 9 | first sample (s), median of 9 |"
echo "|---|---|---|"
for i in "${!binaries[@]}"; do : > "$work/start-$i"; done
for _ in $(seq 9); do
  for i in "${!binaries[@]}"; do
    bin="${binaries[$i]}"
    s=$(wall "$bin" scenes)
    f=$(wall "$bin" render cornell-box --spp 1 --width 8 --height 8 --quiet -o "$work/f.exr")
    echo "$s $f" >> "$work/start-$i"
  done
done
for i in "${!binaries[@]}"; do
  bin="${binaries[$i]}"
  key="$work/start-$i"
  echo "| $bin | $(cut -d' ' -f1 "$key" | median) | $(cut -d' ' -f2 "$key" | median) |"
done
