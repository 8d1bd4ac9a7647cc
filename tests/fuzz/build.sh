# Sourced by tests/fuzz/run.sh and campaign.sh: tt_fuzz_build TARGET...
# configures and builds the clang libFuzzer build in $build (skipped with
# TT_FUZZ_NO_BUILD=1) and exports the sanitizer options of every fuzz run.
tt_fuzz_build() {
  if [ "${TT_FUZZ_NO_BUILD:-0}" != 1 ]; then
    # Debian's ITK headers refuse clang: the ITK adapters come from a GCC
    # build (the release preset's, built here if absent).
    local itk="${TT_FUZZ_ITK_LIB:-$src/build/lib/libtt_extraction_itk.a}"
    if [ ! -f "$itk" ]; then
      (cd "$src" && cmake --preset release >/dev/null &&
        cmake --build --preset release --target tt_extraction_itk >/dev/null) || return 2
    fi
    CC=clang-14 CXX=clang++-14 cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DTT_FUZZ=ON -DTT_FUZZ_ITK_LIB="$itk" >/dev/null || return 2
    cmake --build "$build" -j"$(nproc 2>/dev/null || echo 2)" \
      --target $(printf 'fuzz_%s ' "$@") >/dev/null || return 2
  fi
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$src/tests/lsan.supp:print_suppressions=0}"
}
