#!/usr/bin/env bash
# `make gallery`: the README's gallery (docs/gallery.md, docs/gallery/) regenerated with
# `strata study` — for the Cornell box, veach-mis, many-lights:1024 and lamp-room (lit through its
# ceiling), the four presets at equal spp (1, 4, 16, 64) and at equal time (0.25, 1, 4 s), 3 seeds
# each, 192 px; then scripts/gallery.py turns the studies into strips, convergence plots and
# efficiency tables. About 8 minutes on 2 cores. The studies stay in out/gallery/ (a rerun continues them).
set -euo pipefail
cd "$(dirname "$0")/.."
strata=${BUILD:-build}/strata
out=out/gallery
mkdir -p "$out"
for scene in cornell-box veach-mis many-lights:1024 lamp-room; do
  name=${scene/:/-}
  for budget in "--spp 1,4,16,64" "--time 0.25,1,4"; do
    kind=${budget%% *}
    # shellcheck disable=SC2086  # $budget is two words on purpose
    "$strata" study "$scene" --vary integrator=reference,bsdf,nee,mis $budget --seeds 3 --size 192 \
      -o "$out/$name-${kind#--}"
  done
done
/usr/bin/python3 scripts/gallery.py "$out" docs
