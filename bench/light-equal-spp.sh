#!/usr/bin/env bash
# The light BVH's guess at equal samples, for two strata binaries (e.g. before and after a change
# to its importance): `bvh` (and `power`, the light array, for scale) under `mis`, `independent`
# samples, the scene's own area sampling, 128×96, SPP spp, mean relMSE (`strata compare`) of
# seeds 1–3 on many-lights:1024 and :16384 (or ROOM:LIGHTS), direct light only and full paths,
# against 2048-spp `bvh` references rendered once by BEFORE into DIR (kept there, so that reruns
# compare against the same ones). Deterministic: the numbers do not depend on the load.
# Usage: bench/light-equal-spp.sh BEFORE_STRATA AFTER_STRATA DIR
# Environment: SPP (16), ROOM (many-lights; or many-lights-sun), LIGHTS (1024 16384).
set -euo pipefail
before=$1
after=$2
dir=$3
spp=${SPP:-16}
mkdir -p "$dir"
render() {  # binary scene depth selector spp seed output
  "$1" render "${ROOM:-many-lights}:$2" --integrator mis --sampler independent --light-select "$4" \
    --max-depth "$3" --spp "$5" --seed "$6" --width 128 -q -o "$7"
}
relmse() {
  "$1" compare "$2" "$3" | sed -n 's/.*relMSE[ =:]*\([0-9.eE+-]*\).*/\1/p' | head -1
}
echo "| scene | depth | power (before) | bvh, before | bvh, after | after / before |"
echo "|---|---|---|---|---|---|"
for lights in ${LIGHTS:-1024 16384}; do
  for depth in 1 64; do
    ref="$dir/ref-$lights-$depth.exr"
    [ -f "$ref" ] || render "$before" "$lights" "$depth" bvh 2048 999 "$ref"
    declare -A mean=()
    for case in power:before bvh:before bvh:after; do
      select=${case%:*}
      bin=$before
      [ "${case#*:}" = after ] && bin=$after
      sum=0
      for seed in 1 2 3; do
        render "$bin" "$lights" "$depth" "$select" "$spp" "$seed" "$dir/test.exr"
        sum=$(python3 -c "print($sum + $(relmse "$before" "$dir/test.exr" "$ref"))")
      done
      mean[$case]=$(python3 -c "print(f'{$sum / 3:.4f}')")
    done
    ratio=$(python3 -c "print(f'{${mean[bvh:after]} / ${mean[bvh:before]}:.3f}')")
    echo "| ${ROOM:-many-lights}:$lights | $depth | ${mean[power:before]} | ${mean[bvh:before]} | ${mean[bvh:after]} | $ratio |"
  done
done
rm -f "$dir/test.exr"
