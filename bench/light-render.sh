#!/usr/bin/env bash
# What a light pick costs inside a render, for two strata binaries (e.g. before and after a change
# to the light BVH), in one sitting: `power` and `bvh` renders at equal spp, 1 thread, RUNS rounds
# with the binaries and selectors alternating within each round, and per binary the median render
# seconds of each selector and bvh's extra seconds (its walks and pmf replays, less the light
# array's picks: both selectors pick at the same vertices, since NEE does not change the path).
# Divide by the number of picks (NEE vertices), not by shadow rays: a pick whose point faces away
# or lies below the horizon casts none (about 40 % of them on many-lights:16384, callgrind). The
# machine is shared: compare only numbers from one run of this script.
# Usage: bench/light-render.sh BEFORE_STRATA AFTER_STRATA
# Environment: RUNS (4), SCENE (many-lights:16384), SPP (48), WIDTH (128).
set -euo pipefail
before=$1
after=$2
runs=${RUNS:-4}
scene=${SCENE:-many-lights:16384}
spp=${SPP:-48}
width=${WIDTH:-128}
out=$(mktemp -d)
for run in $(seq "$runs"); do
  for select in power bvh; do
    for which in before after; do
      bin=$before
      [ "$which" = after ] && bin=$after
      "$bin" render "$scene" --integrator mis --light-select "$select" --spp "$spp" \
        --width "$width" --threads 1 -q -o "$out/image.exr" --stats "$out/$which-$select-$run.json"
    done
  done
  echo "round $run of $runs" >&2
done
python3 - "$out" "$runs" "$scene" <<'EOF'
import json, statistics, sys
out, runs, scene = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def stats(which, select):
    runs_ = [json.load(open(f"{out}/{which}-{select}-{r}.json")) for r in range(1, runs + 1)]
    return statistics.median(s["render_seconds"] for s in runs_)
print(f"| {scene} | power, s (median of {runs}) | bvh, s | bvh / power | bvh − power, s |")
print("|---|---|---|---|---|")
for which in ("before", "after"):
    p, b = stats(which, "power"), stats(which, "bvh")
    print(f"| {which} | {p:.3f} | {b:.3f} | {b / p:.2f}× | {b - p:.3f} |")
EOF
rm -r "$out"
