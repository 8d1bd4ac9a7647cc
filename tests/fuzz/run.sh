#!/usr/bin/env bash
# Run every libFuzzer target for a bounded time and keep what it finds.
#   tests/fuzz/run.sh [SECONDS_PER_TARGET=60] [TARGET...]
# Builds the clang fuzz build in $TT_FUZZ_BUILD (default build-fuzz beside
# the sources) unless TT_FUZZ_NO_BUILD=1.  New corpus entries go to a work
# directory (the committed seeds stay small); any crash, leak or timeout is
# copied into tests/fuzz/regressions/<target>/ (replayed by ctest) and the
# script exits 1.
# TT_FUZZ_STRICT=0 (report only; tests/run.sh, i.e. CI, is strict unless told): findings are printed and
# kept under $TT_FUZZ_FINDINGS (default <build>/findings) instead of the source
# tree, and the exit status is 0: a fuzzer that happens to find something new in
# 30 s must not make CI fail at random; the committed corpora and regressions
# are replayed deterministically by ctest, and a developer turns each finding
# into a regression input (or a tests/fuzz/known/ entry for third-party code).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/../.." && pwd)"
secs="${1:-60}"
shift || true
build="${TT_FUZZ_BUILD:-$src/build-fuzz}"
work="${TT_FUZZ_WORK:-$build/fuzz-work}"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(swc tre vtp_paths mesh_read tree_mesh dicom vtp_read)
fi
if [ "${TT_FUZZ_NO_BUILD:-0}" != 1 ]; then
  # Debian's ITK headers refuse clang: the ITK adapters come from a GCC build
  # (the release preset's, built here if absent).
  itk="${TT_FUZZ_ITK_LIB:-$src/build/lib/libtt_extraction_itk.a}"
  if [ ! -f "$itk" ]; then
    cmake --preset release >/dev/null && cmake --build --preset release --target tt_extraction_itk \
      >/dev/null || exit 2
  fi
  CC=clang-14 CXX=clang++-14 cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTT_FUZZ=ON -DTT_FUZZ_ITK_LIB="$itk" >/dev/null || exit 2
  cmake --build "$build" -j"$(nproc 2>/dev/null || echo 2)" \
    --target $(printf 'fuzz_%s ' "${targets[@]}") >/dev/null || exit 2
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$src/tests/lsan.supp:print_suppressions=0}"
strict="${TT_FUZZ_STRICT:-1}"
if [ "$strict" = 1 ]; then keep="$here/regressions"; else keep="${TT_FUZZ_FINDINGS:-$build/findings}"; fi
found=0
for t in "${targets[@]}"; do
  exe="$build/bin/fuzz_$t"
  [ -x "$exe" ] || { echo "fuzz: $exe missing" >&2; found=1; continue; }
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  echo "== fuzz_$t for ${secs}s" >&2
  (cd "$work/$t" && "$exe" -max_total_time="$secs" -timeout=20 -rss_limit_mb=2048 \
      -max_len=65536 -artifact_prefix="$work/$t/artifacts/" \
      "$work/$t/corpus" "$here/corpus/$t" >"$work/$t/log" 2>&1)
  rc=$?
  grep -E '^(#[0-9]+ *DONE|Done)|stat::number_of_executed_units' "$work/$t/log" | tail -1 >&2
  shopt -s nullglob
  arts=("$work/$t/artifacts/"*)
  shopt -u nullglob
  if [ $rc -ne 0 ] || [ ${#arts[@]} -gt 0 ]; then
    found=1
    mkdir -p "$keep/$t"
    for a in "${arts[@]}"; do cp "$a" "$keep/$t/"; done
    echo "fuzz_$t: FOUND a problem (exit $rc): see $work/$t/log; inputs copied to" \
         "$keep/$t/" >&2
    grep -m3 -E 'ERROR|FUZZ_ASSERT|runtime error' "$work/$t/log" >&2
  fi
done
if [ "$strict" != 1 ] && [ $found -ne 0 ]; then
  echo "fuzz: findings above are kept in $keep (report only: TT_FUZZ_STRICT=0)" >&2
  exit 0
fi
exit $found
