#!/usr/bin/env bash
# BM_LightPick of two strata_bench binaries (e.g. before and after a change to the light BVH), in
# one sitting: RUNS rounds, the two binaries alternating within each round, and per case the
# median ns per pick of each binary and their ratio. The machine is shared and noisy: compare only
# numbers from one run of this script. Usage: bench/light-pick.sh BEFORE_BENCH AFTER_BENCH
# Environment: RUNS (5), FILTER (the BVH at 1k, 16k and 64k lights).
set -euo pipefail
before=$1
after=$2
runs=${RUNS:-5}
filter=${FILTER:-'BM_LightPick/(1024|16384|65536)/1$'}
out=$(mktemp -d)
for run in $(seq "$runs"); do
  for which in before after; do
    bin=$before
    [ "$which" = after ] && bin=$after
    "$bin" --benchmark_filter="$filter" --benchmark_out="$out/$which-$run.json" \
      --benchmark_out_format=json >/dev/null 2>&1
  done
  echo "round $run of $runs" >&2
done
python3 - "$out" "$runs" <<'EOF'
import json, statistics, sys
out, runs = sys.argv[1], int(sys.argv[2])
ns = {}
for which in ("before", "after"):
    for run in range(1, runs + 1):
        for b in json.load(open(f"{out}/{which}-{run}.json"))["benchmarks"]:
            ns.setdefault((b["name"], which), []).append(b["ns/pick"])
print(f"| case | before, ns per pick (median of {runs}) | after | before / after |")
print("|---|---|---|---|")
for name in sorted({n for n, _ in ns}, key=lambda n: int(n.split("/")[1])):
    b, a = statistics.median(ns[(name, "before")]), statistics.median(ns[(name, "after")])
    print(f"| {name} | {b:.0f} | {a:.0f} | {b / a:.2f}× |")
EOF
rm -r "$out"
