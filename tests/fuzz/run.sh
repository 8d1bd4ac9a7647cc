#!/usr/bin/env bash
# CI fuzzing, deterministic: every libFuzzer target runs from a fixed seed
# for a fixed number of runs over the committed corpus and regression inputs
# only, in a fresh temporary work directory, so a given commit always passes
# or always fails.  Any finding (crash, leak, timeout, out-of-memory) fails.
#   tests/fuzz/run.sh [TARGET...]
# Long campaigns with fresh seeds are tests/fuzz/campaign.sh (not CI).
# Builds the clang fuzz build in $TT_FUZZ_BUILD (default build-fuzz beside
# the sources) unless TT_FUZZ_NO_BUILD=1.  TT_FUZZ_SEED overrides the seed
# (default 1) and TT_FUZZ_RUNS_SCALE multiplies every target's runs, both
# for experiments only: CI uses the defaults.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/../.." && pwd)"
build="${TT_FUZZ_BUILD:-$src/build-fuzz}"
seed="${TT_FUZZ_SEED:-1}"
scale="${TT_FUZZ_RUNS_SCALE:-1}"
# Runs per target: each takes roughly 15-40 s of CPU on the 2-core CI box
# (measured figures in the fuzzci notes; the slow targets run the real
# third-party readers).
declare -A runs=([swc]=1100000 [tre]=1000000 [vtp_paths]=550000 [mesh_read]=75000
                 [tree_mesh]=400 [dicom]=3000 [vtp_read]=36000)
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(swc tre vtp_paths mesh_read tree_mesh dicom vtp_read)
fi
source "$here/build.sh"
tt_fuzz_build "${targets[@]}" || exit 2
work="$(mktemp -d "${TMPDIR:-/tmp}/tt-fuzz-ci-XXXXXX")"
trap 'rm -rf "$work"' EXIT
found=0
for t in "${targets[@]}"; do
  exe="$build/bin/fuzz_$t"
  n="${runs[$t]:-}"
  [ -x "$exe" ] && [ -n "$n" ] || { echo "fuzz: $exe missing or no run count" >&2; found=1; continue; }
  n=$((n * scale))
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  echo "== fuzz_$t: seed $seed, $n runs" >&2
  # -seed and -runs fix the sequence of inputs; the new corpus entries go to
  # the empty work corpus (first directory), never into the source tree.
  # Only wall-clock limits could vary with the machine's load: the time-out
  # is generous (a hang, not a slow input: the slowest corpus input takes
  # ~11 s under ASan alone, 21 s wall on a loaded box) and slow units are not
  # reported (libFuzzer's slow-unit-* artifacts would depend on the load).
  TIMEFORMAT='%R s wall, %U s user + %S s sys'
  { time (cd "$work/$t" && "$exe" -seed="$seed" -runs="$n" -timeout=120 \
      -report_slow_units=100000 -rss_limit_mb=2048 \
      -max_len=65536 -artifact_prefix="$work/$t/artifacts/" -print_final_stats=1 \
      "$work/$t/corpus" "$here/corpus/$t" "$here/regressions/$t" >"$work/$t/log" 2>&1
      echo $? >"$work/$t/rc"); } 2>"$work/$t/time"
  rc=$(cat "$work/$t/rc")
  echo "   $(grep -E '^stat::number_of_executed_units' "$work/$t/log" | tail -1 | tr -s ' '), $(cat "$work/$t/time")" >&2
  shopt -s nullglob
  arts=("$work/$t/artifacts/"{crash,leak,timeout,oom}-*)
  shopt -u nullglob
  if [ $rc -ne 0 ] || [ ${#arts[@]} -gt 0 ]; then
    found=1
    keep="$build/findings/$t"
    mkdir -p "$keep"
    cp "$work/$t/log" "$keep/log"
    for a in "${arts[@]}"; do cp "$a" "$keep/"; done
    echo "fuzz_$t: FOUND a problem (exit $rc) with seed $seed; log and inputs in $keep/" \
         "(fix it and add the minimised input to tests/fuzz/regressions/$t/)" >&2
    grep -m5 -E 'ERROR|FUZZ_ASSERT|runtime error|^    #[0-9] ' "$work/$t/log" >&2
  fi
done
exit $found
