#!/usr/bin/env bash
# The test command (README, .ci/run): installs what it needs, builds, and runs
# the whole suite: release build, then everything under ASan+UBSan+LSan, then
# each fuzz target for TT_FUZZ_SECONDS (default 30) and the replay of its corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
bash apps/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

echo "== release build and tests" >&2
cmake --preset release >/dev/null
cmake --build --preset release -j"$jobs"
ctest --preset release -j"$jobs"

echo "== everything under AddressSanitizer + UndefinedBehaviorSanitizer + LeakSanitizer" >&2
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions="$PWD/tests/lsan.supp":print_suppressions=0 \
  ctest --preset sanitize -j"$jobs"

echo "== fuzz targets, ${TT_FUZZ_SECONDS:-30} s each (clang, libFuzzer), then their replay" >&2
# Strict (TT_FUZZ_STRICT=1): a new finding fails the run and is copied into
# tests/fuzz/regressions/ to become a replayed input.  The third-party
# findings that made this report-only (GDCM's assertions and allocations,
# VTK's XML reader) are refused before those readers run now, and every
# target ran clean for 5-10 min after the fixes.  TT_FUZZ_STRICT=0 reports only.
TT_FUZZ_STRICT="${TT_FUZZ_STRICT:-1}" TT_FUZZ_BUILD="$PWD/build-fuzz" \
  bash tests/fuzz/run.sh "${TT_FUZZ_SECONDS:-30}"
ctest --test-dir build-fuzz -R '^fuzz_replay_' -j"$jobs" --output-on-failure
