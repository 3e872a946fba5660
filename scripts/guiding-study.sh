#!/usr/bin/env bash
# Path guiding measured (README "Path guiding", docs/techniques.md): `strata study` of the mis
# preset with and without --guiding at equal time (training included: a budgeted render's passes
# are the training's too), 3 seeds, 128 px, on the Cornell box, veach-mis, sun-sky and lamp-room
# at 2 s and 8 s, and at 32 s (lamp-room 3 seeds, the Cornell box and veach-mis 2); then
# scripts/plot-guiding.py draws relMSE against seconds and prints the table. The ground truths are
# mis at 2048 spp with independent samples (cached in each study's directory).
set -euo pipefail
cd "$(dirname "$0")/.."
strata=${BUILD:-build}/strata
out=${OUT:-out/guiding}
mkdir -p "$out"
for scene in cornell-box veach-mis sun-sky lamp-room; do
  "$strata" study "$scene" --vary guiding=off,on --time 2,8 --seeds 3 --size 128 \
    --reference-spp 2048 --no-report -o "$out/$scene"
done
"$strata" study lamp-room --vary guiding=off,on --time 32 --seeds 3 --size 128 \
  --reference-spp 2048 --no-report -o "$out-32/lamp-room"
for scene in cornell-box veach-mis; do
  "$strata" study "$scene" --vary guiding=off,on --time 32 --seeds 2 --size 128 \
    --reference-spp 2048 --no-report -o "$out-32/$scene"
done
/usr/bin/python3 scripts/plot-guiding.py "$out" "$out-32" docs/images/guiding-convergence.png
