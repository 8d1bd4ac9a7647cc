#!/usr/bin/env bash
# Benchmark of the whole pipeline (`tubetree run`), end to end, printing wall
# and CPU seconds and peak memory per stage (from report.json) and in total:
#   1. the chest CTA DICOM series  (../shared/data/chest-cta/dicom; target <= 15 s)
#   2. the phantom default study   (`tubetree phantom`;            target <= 20 s)
# usage: bash tests/bench/bench_run.sh [BUILD_DIR]     (default: build)
# Figures only: never part of the test suite.  On a shared machine the wall
# time is mostly waiting; the CPU seconds show the work.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin="${1:-build}/bin/tubetree"
[ -x "$bin" ] || { echo "bench_run: $bin not found (build first)" >&2; exit 2; }
data="${TT_SHARED_DATA:-$(pwd)/../shared/data}"
work=$(mktemp -d "${TMPDIR:-/tmp}/bench_run.XXXXXX")
trap 'rm -rf "$work"' EXIT

report() { # report.json -> a table
  python3 - "$1" "$2" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"{'stage':<10} {'wall s':>8} {'cpu s':>8} {'peak MB':>8}")
for s in r["stages"]:
    print(f"{s['name']:<10} {s['seconds']:8.2f} {s['cpu_seconds']:8.2f} {s['peak_rss_mb']:8.1f}")
wall = sum(s["seconds"] for s in r["stages"]); cpu = sum(s["cpu_seconds"] for s in r["stages"])
peak = max(s["peak_rss_mb"] for s in r["stages"])
m = r["mesh"].get("surface", {}); c = r["checks"] or {}
print(f"{'total':<10} {wall:8.2f} {cpu:8.2f} {peak:8.1f}   (target {sys.argv[2]} s wall)")
print(f"surface {m.get('vertices')} vertices, {m.get('quads', m.get('triangles'))} faces; "
      f"oriented {c.get('oriented')}, closed {c.get('closed')}, "
      f"self-intersections {c.get('self_intersections')}")
PY
}

run_one() { # name input target
  local name=$1 input=$2 target=$3
  echo "== $name: tubetree run $input"
  local t0=$(date +%s.%N)
  "$bin" run "$input" -o "$work/run-$name" --quiet >/dev/null
  local t1=$(date +%s.%N)
  report "$work/run-$name/report.json" "$target"
  echo "process wall (incl. start-up and report): $(awk "BEGIN{printf \"%.2f\", $t1 - $t0}") s"
}

if [ -d "$data/chest-cta/dicom" ]; then
  run_one chest-cta "$data/chest-cta/dicom" 15
else
  echo "== chest-cta: skipped ($data/chest-cta/dicom not found)"
fi
"$bin" phantom -o "$work/phantom" --quiet >/dev/null
run_one phantom "$work/phantom/dicom" 20
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg), cores: $(nproc)"
