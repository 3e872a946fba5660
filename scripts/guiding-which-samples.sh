#!/usr/bin/env bash
# Which samples count in a guided render (README "Path guiding"): guided mis at 128, 31 and 15 spp
# for seeds 1–3 at 128 px on the four guiding scenes; the 15- and 31-spp renders are the 128-spp
# render's first samples (every random number is a function of the sample index), so
# scripts/guiding-which-samples.py forms, from the very same render, the image of every sample, of
# samples ≥ 15 and of samples ≥ 31 (Müller 2017: after training), and prints their relMSE against
# the ground truths scripts/guiding-study.sh cached (run it first).
set -euo pipefail
cd "$(dirname "$0")/.."
strata=${BUILD:-build}/strata
out=${OUT:-out/guiding}
mkdir -p "$out/which-samples"
for scene in lamp-room cornell-box veach-mis sun-sky; do
  for seed in 1 2 3; do
    for spp in 128 31 15; do
      "$strata" render "$scene" --guiding --integrator mis --sampler sobol --size 128 --spp "$spp" \
        --seed "$seed" -q -o "$out/which-samples/$scene-s$seed-$spp.exr"
    done
  done
done
PYTHONPATH=${BUILD:-build}/python /usr/bin/python3 scripts/guiding-which-samples.py "$out" 128 3 \
  lamp-room cornell-box veach-mis sun-sky
