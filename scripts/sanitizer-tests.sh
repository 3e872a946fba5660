#!/usr/bin/env bash
# The fast unit tests under AddressSanitizer and UndefinedBehaviorSanitizer (clang), built in
# build-asan/ by scripts/sanitizer-build.sh (RelWithDebInfo: optimised, with line numbers in the
# reports; the same build as scripts/fuzz-smoke.sh's, which then only builds its harness). UBSan
# aborts on the first error (-fno-sanitize-recover=undefined, halt_on_error=1), so any report
# fails its test.
# Left out (ASAN_EXCLUDE, a ctest -E regex): the tests that are slow by design — Consistency (one
# test per scene) and its twins, SamplerConsistency's replicates, DirectLight's RIS cases, the
# moving triangle's χ², `strata verify` on the Cornell box, on a small veach-mis and its inconclusive case: they converge estimators to
# references) — Signals and TimeBudget (real signals and wall-clock budgets,
# whose timing ASan distorts), the mpirun tests (Mpi*: Open MPI's allocations still held at exit
# are leaks to LeakSanitizer, and each launch costs seconds; the merge of sample ranges runs here),
# install.relocatable (UBSan's checks carry the source files' paths, which the test rightly
# refuses in an installed binary; make test runs it on Release), and the live viewer's window
# tests (view.*: SDL's and libX11's own allocations at exit are not strata's to fix, and were not
# tried under LeakSanitizer; make test runs them on Release).
# Every other test runs; the slowest, LightChi2's grazing spherical
# triangle, takes about 11 s.
# Idempotent: configure and build only redo what changed. Needs clang (scripts/install-deps.sh).
# Environment: ASAN_BUILD (default build-asan), JOBS (default 2), ASAN_EXCLUDE.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${ASAN_BUILD:-build-asan}
jobs=${JOBS:-2}
exclude=${ASAN_EXCLUDE:-'^(Scenes/Consistency|ConsistencyTwin|SamplerConsistency|Signals|TimeBudget)\.|Mpi|WrongLightProbabilities|DirectLight\.ResampledImportanceSampling|LightChi2\.MovingTriangle|Verify\.(PassesEvery|AnUnresolved|OnVeachMis)|^install\.|^view\.'}

start=$(date +%s)
JOBS=$jobs bash scripts/sanitizer-build.sh "$build" strata strata_tests

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
built=$(date +%s)
set +e
(cd "$build" && ctest -j "$jobs" --output-on-failure --timeout 300 -E "$exclude")
rc=$?
set -e
end=$(date +%s)
echo "sanitizer-tests: build $((built - start)) s, tests $((end - built)) s, exit code $rc"
exit "$rc"
