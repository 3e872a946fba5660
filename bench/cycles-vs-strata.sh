#!/usr/bin/env bash
# strata against Blender Cycles 3.4 (Debian's blender) on the Cornell box at equal settings, in
# one run (issue 12): 256², 64 spp, 2 threads, box filter, 64 bounces, no denoising, clamping or
# adaptivity (tools/cycles/README.md has the settings Cycles is given). Each renderer runs RUNS
# times, alternately; the median wall time of each is reported with samples per second and the
# ratio.
#   strata: the whole process (load, Embree build, render, EXR written), `--integrator mis`.
#   Cycles: bpy.ops.render.render as tools/cycles/cornell_box.py times it (scene sync, BVH build,
#           render, EXR written); Blender's own start-up and the OBJ import are not counted.
# Installs blender when missing. Environment: BUILD (default build), SPP (64), SIZE (256),
# RUNS (3), OUT (default /tmp/cycles-vs-strata).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD:-build}
spp=${SPP:-64}
size=${SIZE:-256}
runs=${RUNS:-3}
out=${OUT:-/tmp/cycles-vs-strata}
command -v blender >/dev/null || bash scripts/install-deps.sh blender
mkdir -p "$out"

median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
calc() { awk "BEGIN {printf \"%.6f\", $1}"; }
strata_times=() cycles_times=()
for run in $(seq "$runs"); do
  start=$(date +%s.%N)
  "$build/strata" render scenes/cornell-box/scene.json --integrator mis --spp "$spp" \
    --width "$size" --height "$size" --threads 2 -q -o "$out/strata.exr"
  strata_times+=("$(calc "$(date +%s.%N) - $start")")
  line=$(blender -b --factory-startup --python tools/cycles/cornell_box.py -- scenes/cornell-box \
    "$out/cycles.exr" "$spp" "$size" 2>&1 | grep '^\[cornell_box\] rendered')
  cycles_times+=("$(echo "$line" | sed -E 's/.* in ([0-9.]+) s .*/\1/')")
  echo "run $run: strata ${strata_times[-1]} s, Cycles ${cycles_times[-1]} s" >&2
done
s=$(printf '%s\n' "${strata_times[@]}" | median)
c=$(printf '%s\n' "${cycles_times[@]}" | median)
samples=$((size * size * spp))
echo "| renderer | wall time (median of $runs) | M samples/s |"
echo "|---|---|---|"
printf '| strata `mis` | %.2f s | %.2f |\n' "$s" "$(calc "$samples / $s / 1e6")"
printf '| Cycles 3.4 | %.2f s | %.2f |\n' "$c" "$(calc "$samples / $c / 1e6")"
printf '\nstrata: %.2f× the samples per second of Cycles (%s², %s spp, 2 threads).\n' \
  "$(calc "$c / $s")" "$size" "$spp"
