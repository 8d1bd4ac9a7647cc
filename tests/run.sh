#!/usr/bin/env bash
# The test command (README, .ci/run): installs what it needs, builds, and runs
# the whole suite: release build, then the C code under ASan+UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
bash apps/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

echo "== release build and tests" >&2
cmake --preset release >/dev/null
cmake --build --preset release -j"$jobs"
ctest --preset release -j"$jobs"

echo "== mesher under AddressSanitizer + UndefinedBehaviorSanitizer" >&2
cmake --preset mesher-sanitize >/dev/null
cmake --build --preset mesher-sanitize -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset mesher-sanitize -j"$jobs"
