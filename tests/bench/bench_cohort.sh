#!/usr/bin/env bash
# Cohort throughput (a benchmark, not a test): N phantom studies (--random-seed 1..N)
# run one after the other with `tubetree run` (its default 2 threads), then as one
# Snakemake cohort at --cores C (threads=T per study).  Prints the sum of the single
# runs, the cohort's wall time and ratio = cohort / (sum / C) (target <= 1.3 for N=20, C=2).
# Also the glue overhead: wall - (the studies' pipeline seconds inside the cohort) / C.
#   bash tests/bench/bench_cohort.sh [TUBETREE] [N] [C] [T] [WORKDIR]
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
tubetree=$(realpath "${1:-$src/build/bin/tubetree}") n=${2:-20} cores=${3:-2} threads=${4:-1}
work=${5:-$(mktemp -d /tmp/bench_cohort.XXXXXX)}
mkdir -p "$work" && cd "$work"
echo "id,input" > studies.csv
for i in $(seq "$n"); do
  [ -d "ph$i" ] || "$tubetree" phantom -o "ph$i" --random-seed "$i" -q >/dev/null
  echo "ph$i,ph$i/dicom" >> studies.csv
done
now() { date +%s.%N; }
sum=0
for i in $(seq "$n"); do
  rm -rf single; t0=$(now)
  "$tubetree" run "ph$i/dicom" -o single -q >/dev/null 2>&1 || echo "ph$i failed alone"
  sum=$(awk -v a="$sum" -v b="$(now)" -v c="$t0" 'BEGIN {print a + b - c}')
done
rm -rf out .snakemake single; t0=$(now)
snakemake -s "$src/apps/cohort/Snakefile" --cores "$cores" -q \
  --config studies=studies.csv out=out tubetree="$tubetree" threads="$threads" > cohort.log 2>&1
wall=$(awk -v b="$(now)" -v c="$t0" 'BEGIN {print b - c}')
ok=$(grep -c ',ok,' out/cohort.csv || true)
printf 'bench_cohort: %d studies (%d ok), single runs %.1f s in all, cohort at --cores %d (threads=%d) %.1f s, ratio %.2f (target <= 1.3); load %s\n' \
  "$n" "$ok" "$sum" "$cores" "$threads" "$wall" "$(awk -v w="$wall" -v s="$sum" -v c="$cores" 'BEGIN {print w / (s / c)}')" \
  "$(cut -d' ' -f1-3 /proc/loadavg)"
# the glue's share, whatever the load: wall time beyond the studies' own pipeline seconds
# (report.json, as run inside the cohort) spread over the C cores
work_s=$(cat out/*/status.json | sed -n 's/^ *"seconds": *\([0-9.]*\).*/\1/p' | awk '{s += $1} END {print s}')
printf 'bench_cohort: inside the cohort the studies took %.1f s of pipeline in all (%.1f s each, %.1f s alone); wall - that / %d = %.1f s of Snakemake and glue (%.2f s per study)\n' \
  "$work_s" "$(awk -v w="$work_s" -v n="$n" 'BEGIN {print w / n}')" "$(awk -v s="$sum" -v n="$n" 'BEGIN {print s / n}')" \
  "$cores" "$(awk -v w="$wall" -v s="$work_s" -v c="$cores" 'BEGIN {print w - s / c}')" \
  "$(awk -v w="$wall" -v s="$work_s" -v c="$cores" -v n="$n" 'BEGIN {print (w - s / c) / n}')"
echo "bench_cohort: work folder $work"
