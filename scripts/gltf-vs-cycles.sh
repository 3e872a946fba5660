#!/bin/sh
# Renders the Khronos glTF sample models that have a Cycles render beside them (a directory laid
# out as ../shared/gltf-samples: MODEL/MODEL.glb|gltf, cycles/NAME_cam.json, cycles/NAME_cy.exr)
# with strata on the same camera and constant white sky (320 px, 64 spp, max depth 16), and
# prints, per model, the ratio of strata's image mean to Cycles' (the mean over pixels and
# channels). Not part of the tests: the models are not in the repository.
#   scripts/gltf-vs-cycles.sh SAMPLES_DIR OUT_DIR [STRATA_BINARY]
# Needs oiiotool (Debian's openimageio-tools) for the means and the side-by-side PNGs.
set -eu
samples=$(cd "$1" && pwd)
out=$2
strata=${3:-build/strata}
mkdir -p "$out"
mean() { oiiotool --stats "$1" | awk '/Stats Avg/ {print ($3 + $4 + $5) / 3}'; }
printf '| model | strata/Cycles mean | strata s |\n|---|---|---|\n'
for cam in "$samples"/cycles/*_cam.json; do
  name=$(basename "$cam" _cam.json)
  case $name in
    AlphaBlend) model=AlphaBlendModeTest ;; EmissiveStrength) model=EmissiveStrengthTest ;;
    MetalRough) model=MetalRoughSpheresNoTextures ;; NegScale) model=NegativeScaleTest ;;
    Orientation) model=OrientationTest ;; TexSettings) model=TextureSettingsTest ;;
    *) model=$name ;;
  esac
  file=$(ls "$samples/$model/$model".gl* | head -n 1)
  python3 - "$cam" "$file" "$out/$name.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
scene = {"film": {"width": 320, "height": max(1, round(320 / c["aspect"]))},
         "render": {"spp": 64, "max_depth": 16}, "environment": {"radiance": [1, 1, 1]},
         "camera": {"type": "perspective", "position": c["position"], "look_at": c["look_at"], "up": c["up"],
                    "fov_y": c["fov_y"]},
         "shapes": [{"type": "gltf", "file": sys.argv[2]}]}
json.dump(scene, open(sys.argv[3], "w"), indent=1)
PY
  start=$(date +%s.%N)
  "$strata" render "$out/$name.json" --quiet -o "$out/$name.exr" 2> "$out/$name.log" || true
  seconds=$(echo "$(date +%s.%N) - $start" | bc)
  cy="$samples/cycles/${name}_cy.exr"
  ratio=$(echo "$(mean "$out/$name.exr") / $(mean "$cy")" | bc -l)
  oiiotool "$out/$name.exr" --ch R,G,B "$cy" --ch R,G,B --mosaic 2x1 --colorconvert linear sRGB -o "$out/$name-vs-cycles.png"
  printf '| %s | %.3f | %.1f |\n' "$model" "$ratio" "$seconds"
done
