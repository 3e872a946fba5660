#!/usr/bin/env bash
# Path guiding measured (README "Path guiding", docs/techniques.md): `strata study` of the mis
# preset with and without --guiding at equal time (training included: a budgeted render's passes
# are the training's too), 3 seeds, 128 px, on the Cornell box, veach-mis, sun-sky, lamp-room and
# slit-room at 2 s, 8 s and 32 s; then scripts/plot-guiding.py draws relMSE against seconds and
# prints the table. The ground truths are mis at 2048 spp with independent samples (cached in each
# study's directory). About 31 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
strata=${BUILD:-build}/strata
out=${OUT:-out/guiding}
mkdir -p "$out"
for scene in cornell-box veach-mis sun-sky lamp-room slit-room; do
  "$strata" study "$scene" --vary guiding=off,on --time 2,8,32 --seeds 3 --size 128 \
    --reference-spp 2048 --no-report -o "$out/$scene"
done
/usr/bin/python3 scripts/plot-guiding.py "$out" docs/images/guiding-convergence.png
