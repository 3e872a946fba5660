#!/usr/bin/env bash
# The sanitizer build that scripts/sanitizer-tests.sh and scripts/fuzz-smoke.sh share, so that CI
# compiles the code base once for both: clang, AddressSanitizer + UndefinedBehaviorSanitizer
# (-fno-sanitize-recover=undefined: UBSan aborts on the first error), RelWithDebInfo with line
# tables only (optimised, with line numbers in the reports), the unit tests, and the libFuzzer
# harness (STRATA_BUILD_FUZZ; fuzz/CMakeLists.txt gives the loader's files libFuzzer's coverage
# instrumentation). strata_lib is a unity build (STRATA_UNITY_LIB): the CLI files share CLI11 and
# nlohmann/json, most of the library's compile time, compiled once instead of once per file.
# Usage: scripts/sanitizer-build.sh BUILD_DIR TARGET...: configures BUILD_DIR, builds the targets.
# Idempotent: configure and build only redo what changed (the second script to run finds the
# library built). Needs clang (scripts/install-deps.sh installs it). Environment: JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1
shift

if ! command -v clang++ >/dev/null; then
  echo "sanitizer-build: clang++ not found: run scripts/install-deps.sh" >&2
  exit 2
fi

flags='-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined'
# CMAKE_CXX_COMPILER rather than CXX: a build directory configured with another compiler (the
# sanitizer build was gcc's) is reconfigured from scratch instead of silently kept.
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO='-O2 -gline-tables-only -DNDEBUG' \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  -DSTRATA_BUILD_TESTS=ON -DSTRATA_BUILD_FUZZ=ON -DSTRATA_BUILD_BENCH=OFF -DSTRATA_UNITY_LIB=ON \
  -DSTRATA_BUILD_PYTHON=OFF \
  >/dev/null
cmake --build "$build" -j "${JOBS:-2}" --target "$@"
