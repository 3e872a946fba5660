#!/usr/bin/env bash
# Fuzz smoke test of the scene loader: builds fuzz/fuzz_scene (libFuzzer, clang, ASan + UBSan) in
# build-asan/, the sanitizer build it shares with scripts/sanitizer-tests.sh
# (scripts/sanitizer-build.sh: after that script only the harness is left to build), and runs it
# for 60 s from seeds assembled here from scenes/, tests/corpus/ and tests/corpus-valid/ (written
# to build-asan/seeds/ on every run; nothing of it is committed).
# Exit 0: no finding. Non-zero: a finding; the input is in build-asan/findings/ and
#   build-asan/fuzz/fuzz_scene build-asan/findings/crash-…  reproduces it.
# Idempotent: configure and build only redo what changed; build-asan/fuzz-corpus/ keeps the inputs
# found so far for the next run. Needs clang (scripts/install-deps.sh installs it).
# Environment: FUZZ_SECONDS (default 60), FUZZ_SEED (default 1: the same mutations in every CI
# run, so CI stays reproducible), FUZZ_BUILD (default ASAN_BUILD, else build-asan), JOBS
# (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${FUZZ_BUILD:-${ASAN_BUILD:-build-asan}}
seconds=${FUZZ_SECONDS:-60}

echo "fuzz-smoke: building $build/fuzz/fuzz_scene"
bash scripts/sanitizer-build.sh "$build" fuzz_scene >/dev/null

# Seeds in the harness's format (fuzz/fuzz_scene.cpp): scene.json, then "----", the first OBJ
# (or glTF/GLB) of the folder, "----", its first MTL (or glTF .bin).
seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds" "$build/fuzz-corpus" "$build/findings"
n=0
for dir in scenes/*/ tests/corpus/*/ tests/corpus-valid/*/; do
  scene="${dir}scene.json"
  [ -f "$scene" ] || continue  # a case whose scene.json is a directory has nothing to seed
  obj=$(find "$dir" -maxdepth 2 -type f \( -name '*.obj' -o -name '*.gltf' -o -name '*.glb' \) |
    LC_ALL=C sort | sed -n 1p)
  mtl=$(find "$dir" -maxdepth 2 -type f \( -name '*.mtl' -o -name '*.bin' \) | LC_ALL=C sort |
    sed -n 1p)
  n=$((n + 1))
  {
    cat "$scene"
    if [ -n "$obj" ] || [ -n "$mtl" ]; then
      printf '\n----\n'
      [ -n "$obj" ] && cat "$obj"
      if [ -n "$mtl" ]; then
        printf '\n----\n'
        cat "$mtl"
      fi
    fi
  } >"$seeds/seed-$(printf '%03d' "$n")"
done
# pbrt-v4 seeds: "pbrt", the scene.pbrt, "----", its first PLY (or included .pbrt).
for dir in scenes/*/ tests/pbrt/*/ tests/corpus/*/ tests/corpus-valid/*/; do
  scene="${dir}scene.pbrt"
  [ -f "$scene" ] || continue
  part=$(find "$dir" -maxdepth 1 -type f \( -name '*.ply' -o \( -name '*.pbrt' ! -name scene.pbrt \) \) |
    LC_ALL=C sort | sed -n 1p)
  n=$((n + 1))
  {
    printf 'pbrt\n'
    cat "$scene"
    if [ -n "$part" ]; then
      printf '\n----\n'
      cat "$part"
    fi
  } >"$seeds/seed-$(printf '%03d' "$n")"
done
echo "fuzz-smoke: $n seeds; fuzzing for $seconds s"

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
log="$build/fuzz.log"
set +e
"$build/fuzz/fuzz_scene" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
  -max_len=16384 -dict=fuzz/scene.dict -artifact_prefix="$build/findings/" -print_final_stats=1 \
  "$build/fuzz-corpus" "$seeds" >"$log" 2>&1
rc=$?
set -e
grep -E '^stat::number_of_executed_units|^stat::new_units_added|^stat::peak_rss_mb|Done [0-9]+ runs' "$log" || true
if [ "$rc" -ne 0 ]; then
  echo "fuzz-smoke: FINDING (libFuzzer exit code $rc); the end of $log:" >&2
  tail -n 40 "$log" >&2
  ls -1 "$build"/findings/ >&2 || true
  exit 1
fi
echo "fuzz-smoke: no finding"
