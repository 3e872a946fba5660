#!/usr/bin/env bash
# Installs the Debian 12 packages strata builds with, only those that are missing, and any more
# named as arguments (`install-deps.sh blender` for bench/cycles-vs-strata.sh).
# Idempotent: a second run does nothing. Uses sudo when not root. Non-interactive (CI has no stdin).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libembree-dev        # ray queries (Embree 3)
  libtbb-dev           # threads (oneTBB)
  libopenexr-dev       # EXR output (OpenEXR 3)
  libstb-dev           # PNG output (stb_image_write)
  libtinyobjloader-dev # OBJ/MTL meshes
  libtinygltf-dev      # glTF 2.0 scenes
  nlohmann-json3-dev   # scene files
  zlib1g-dev           # gzip'd PLY meshes of pbrt-v4 scenes
  libcli11-dev         # command line
  libfmt-dev           # formatting
  libgtest-dev         # unit tests
  libbenchmark-dev     # micro-benchmarks
  clang                # scripts/sanitizer-build.sh: ASan/UBSan tests, libFuzzer harness (fuzz/)
  libclang-rt-14-dev   # libFuzzer and the sanitizer runtimes for clang (only recommended by clang)
  python3-matplotlib   # every plot: the studies', `strata mc`'s and `strata study`'s (scripts/*.py)
  pybind11-dev         # the Python module (python/)
  python3-dev          # the Python module's headers and libpython
  python3-numpy        # the Python module's arrays (Image.rgb, .variance)
  python3-pytest       # the Python module's tests (python/tests, run by CTest)
  chromium             # the test that opens `strata study`'s index.html in a real (headless) browser
  openmpi-bin          # mpirun: `mpirun -n K strata render` and its tests (distributed/)
  libopenmpi-dev       # MPI's headers and library (CMake builds strata with MPI when found)
  libsdl2-dev          # strata-view, the live viewer's window (`strata view`)
  xvfb                 # the viewer's tests: a virtual X server
  xdotool              # the viewer's tests: keys sent to its window
  x11-apps             # the viewer's tests: xwd reads the window's pixels
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" </dev/null
