#!/usr/bin/env bash
# The test command (README, .ci/run): installs what it needs, builds, and runs
# the whole suite: the mesher floor alone (libc and libm only), the release
# build, then everything under ASan+UBSan+LSan, then each fuzz target for a
# fixed seed and number of runs, and the replay of its corpus.  The ci-*
# presets: warnings are errors (TT_WERROR).
set -euo pipefail
cd "$(dirname "$0")/.."
bash apps/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

echo "== the mesher floor alone: no ITK/VTK/GDCM/OpenSubdiv, only libc and libm" >&2
cmake --preset ci-mesher >/dev/null
cmake --build --preset ci-mesher -j"$jobs"
ctest --preset ci-mesher -j"$jobs"

echo "== release build and tests" >&2
cmake --preset ci-release >/dev/null
cmake --build --preset ci-release -j"$jobs"
ctest --preset ci-release -j"$jobs"

echo "== everything under AddressSanitizer + UndefinedBehaviorSanitizer + LeakSanitizer" >&2
cmake --preset ci-sanitize >/dev/null
cmake --build --preset ci-sanitize -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions="$PWD/tests/lsan.supp":print_suppressions=0 \
  ctest --preset ci-sanitize -j"$jobs"

echo "== fuzz targets: fixed seed, fixed runs (clang, libFuzzer), then their replay" >&2
# Deterministic: every target runs from the same seed for the same number of
# runs over the committed corpus and regressions, in a fresh temporary
# directory, so a commit always passes or always fails; any finding fails.
# Long campaigns with fresh seeds: tests/fuzz/campaign.sh (not CI).
TT_FUZZ_BUILD="$PWD/build-fuzz" bash tests/fuzz/run.sh
ctest --test-dir build-fuzz -R '^fuzz_replay_' -j"$jobs" --output-on-failure
