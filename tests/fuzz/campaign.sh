#!/usr/bin/env bash
# Long fuzz campaigns outside CI, with fresh random seeds.
#   tests/fuzz/campaign.sh HOURS [TARGET...]
# HOURS (fractional allowed: 0.25 = 15 min) is the campaign's wall time,
# split evenly over the targets (default: all), run one after the other.
# Each target runs in libFuzzer's fork mode with TT_FUZZ_JOBS parallel jobs
# (default 1; at most the cores you may use), continuing after a crash,
# leak, timeout or out-of-memory, over its corpus (kept between campaigns
# in <build>/campaign/<target>/corpus, seeded by the committed corpus and
# regressions).  Each finding is minimised (-minimize_crash=1) and copied
# into tests/fuzz/regressions/<target>/ as <kind>_<top frame>_<hash><ext>,
# where ctest replays it: commit it with its fix.  Artifacts of one
# signature (kind and top frame) are one bug found again: only the first is
# minimised and copied.  Ends with a report (target, CPU seconds, executions,
# findings = distinct signatures, raw artifacts, wall seconds); exit 1 if
# anything was found.
# Builds like run.sh (TT_FUZZ_BUILD, TT_FUZZ_NO_BUILD).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/../.." && pwd)"
build="${TT_FUZZ_BUILD:-$src/build-fuzz}"
hours="${1:-}"
shift || true
if ! [[ "$hours" =~ ^[0-9]*\.?[0-9]+$ ]]; then
  echo "usage: tests/fuzz/campaign.sh HOURS [TARGET...]" >&2
  exit 2
fi
jobs="${TT_FUZZ_JOBS:-1}"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(swc tre vtp_paths mesh_read tree_mesh dicom vtp_read)
fi
secs=$(awk -v h="$hours" -v n="${#targets[@]}" 'BEGIN { s = int(h * 3600 / n); print s < 10 ? 10 : s }')
declare -A ext=([swc]=.swc [tre]=.tre [vtp_paths]=.bin [mesh_read]=.bin [tree_mesh]=.bin
                [dicom]=.bin [vtp_read]=.vtp)
source "$here/build.sh"
tt_fuzz_build "${targets[@]}" || exit 2
report="$build/campaign/report.txt"
mkdir -p "$build/campaign"
printf '%-10s %10s %12s %9s %9s %8s  %s\n' target cpu_s execs findings artifacts wall_s "(campaign $hours h, $jobs job(s), $(git -C "$src" rev-parse --short HEAD 2>/dev/null))" >"$report"
total=0

# A descriptive name for a finding: its kind (for a crash, the sanitizer's
# error, e.g. crash_SEGV) and the first stack frame outside the sanitizer,
# libFuzzer and the target's entry point (or, for a finding in the entry
# point itself such as a FUZZ_ASSERT, the target's line), from a replay.
# signature_of prints it without the hash: findings of one signature are one
# bug found again, minimised and copied once.
signature_of() {
  local exe="$1" input="$2" kind="$3" out err frame
  out=$("$exe" -runs=1 -timeout=30 -rss_limit_mb=2048 "$input" 2>&1)
  err=$(printf '%s\n' "$out" | sed -nE 's/.*ERROR: [A-Za-z]+Sanitizer: ([A-Za-z-]+).*/\1/p' | head -1)
  [ "$kind" = crash ] && [ -n "$err" ] && kind="crash_${err//-/_}"
  frame=$(printf '%s\n' "$out" | grep -E '^ +#[0-9]+ 0x[0-9a-f]+ in ' |
          sed -E 's/^ +#[0-9]+ 0x[0-9a-f]+ in ([^ (]+).*/\1/' |
          grep -vE '^(__|_start|abort|raise|gsignal|fuzzer::|LLVMFuzzer|malloc|calloc|realloc|operator|free|__asan|__sanitizer|__ubsan|std::|tt_fuzz|fuzz_|main$)' |
          head -1 | sed -E 's/[^A-Za-z0-9_]+/_/g; s/^_+//; s/_+$//' | cut -c1-60)
  if [ -z "$frame" ]; then
    frame=$(printf '%s\n' "$out" | grep -m1 -E ' in LLVMFuzzerTestOneInput ' |
            sed -nE 's/.*fuzz_([a-z_]+)\.c:([0-9]+).*/\1_line\2/p')
  fi
  echo "${kind}_${frame:-unknown}"
}

for t in "${targets[@]}"; do
  exe="$build/bin/fuzz_$t"
  [ -x "$exe" ] || { echo "campaign: $exe missing" >&2; continue; }
  dir="$build/campaign/$t"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  rm -f "$dir/artifacts/"*
  echo "== fuzz_$t: ${secs} s, fork mode, $jobs job(s), fresh seeds" >&2
  TIMEFORMAT='%U %S %R'
  { time (cd "$dir" && "$exe" -fork="$jobs" -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
      -max_total_time="$secs" -timeout=30 -report_slow_units=100000 -rss_limit_mb=2048 -max_len=65536 \
      -artifact_prefix="$dir/artifacts/" "$dir/corpus" "$here/corpus/$t" "$here/regressions/$t" \
      >"$dir/log" 2>&1); } 2>"$dir/time"
  cpu=$(awk '{ printf "%.0f", $1 + $2 }' "$dir/time")
  wall=$(awk '{ printf "%.0f", $3 }' "$dir/time")
  execs=$(grep -aoE '^#[0-9]+' "$dir/log" | tail -1 | tr -d '#')
  found=0 raw=0
  declare -A seen=()
  shopt -s nullglob
  for a in "$dir/artifacts/"{crash,leak,timeout,oom}-*; do
    base=$(basename "$a")
    kind=${base%%-*}
    raw=$((raw + 1))
    sig=$(signature_of "$exe" "$a" "$kind")
    if [ -n "${seen[$sig]:-}" ]; then
      echo "   again: $base ($sig, as ${seen[$sig]})" >&2
      continue
    fi
    min="$dir/min-$base"
    cp "$a" "$min"
    if [ "$kind" = crash ] || [ "$kind" = leak ]; then
      (cd "$dir" && "$exe" -minimize_crash=1 -runs=20000 -max_total_time=120 -timeout=30 \
          -rss_limit_mb=2048 -exact_artifact_path="$min" "$a" >"$dir/minimize-$base.log" 2>&1)
      [ -s "$min" ] || cp "$a" "$min"
    fi
    n="${sig}_$(sha1sum "$min" | cut -c1-8)${ext[$t]:-.bin}"
    seen[$sig]=$n
    mkdir -p "$here/regressions/$t"
    cp "$min" "$here/regressions/$t/$n"
    echo "   finding: tests/fuzz/regressions/$t/$n ($(stat -c %s "$min") bytes, from $base)" >&2
    found=$((found + 1))
  done
  shopt -u nullglob
  unset seen
  total=$((total + found))
  printf '%-10s %10s %12s %9s %9s %8s\n' "$t" "$cpu" "${execs:-?}" "$found" "$raw" "$wall" >>"$report"
done
cat "$report"
echo "(logs and corpora in $build/campaign/; report in $report)"
[ $total -eq 0 ]
