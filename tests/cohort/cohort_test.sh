#!/usr/bin/env bash
# The cohort workflow (apps/cohort/Snakefile) on 4 studies: a phantom DICOM series, the
# phantom's centerline tree (SWC), a folder with no DICOM in it and a CT without contrast
# (refused: exit 9).  Expects 2 ok rows, 2 failed rows with tubetree's messages, the
# gallery, and a rerun that does nothing.
#   cohort_test.sh TUBETREE WORKDIR [PROFILE]   (PROFILE: run through --profile, e.g. Slurm)
set -euo pipefail
tubetree=$1 work=$2 profile=${3:-}
src=$(cd "$(dirname "$0")/../.." && pwd)
if ! command -v snakemake >/dev/null; then
  echo "skipped: snakemake is not installed (bash apps/install-deps.sh)"; exit 77
fi
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work" && cd "$work"
"$tubetree" phantom -o phantom --random-seed 3 --size 120,120,96 -q
"$tubetree" phantom -o plain --kind ct-plain --random-seed 3 --size 120,120,96 -q
mkdir notdicom && echo "not an image" > notdicom/readme.txt
printf 'id,input,seed\nct,phantom/dicom,\ntree,phantom/truth.swc,\nbroken,notdicom,\nplain,plain/dicom,\n' > studies.csv

call=(snakemake -s "$src/apps/cohort/Snakefile" --cores 2
      --config studies=studies.csv out=out tubetree="$tubetree" options="--level 1")
[ -n "$profile" ] && call+=(--profile "$profile")
"${call[@]}" > run1.log 2>&1 || { cat run1.log; fail "the cohort run failed"; }

csv=out/cohort.csv
[ -f "$csv" ] || fail "no $csv"
cat "$csv"
head -1 "$csv" | grep -qx 'id,status,exit,message,trees,segments,branches,quads,tube_p95,joint_p95,seconds,peak_mb,warnings' \
  || fail "cohort.csv header"
[ "$(tail -n +2 "$csv" | wc -l)" -eq 4 ] || fail "cohort.csv should have 4 rows"
python3 - "$csv" <<'PY' || fail "cohort.csv rows"
import csv, sys
rows = {r["id"]: r for r in csv.DictReader(open(sys.argv[1]))}
for sid in ("ct", "tree"):
    r = rows[sid]
    assert r["status"] == "ok" and r["exit"] == "0" and r["message"] == "", r
    assert int(r["trees"]) >= 1 and int(r["segments"]) > 3 and int(r["branches"]) > 1, r
    assert int(r["quads"]) > 100 and float(r["seconds"]) > 0 and float(r["peak_mb"]) > 1, r
    assert r["tube_p95"] != "" and r["joint_p95"] != "", r
b = rows["broken"]
assert b["status"] == "failed" and b["exit"] not in ("", "0"), b
assert "no DICOM images" in b["message"] and "notdicom" in b["message"], b
assert b["quads"] == "", b
p = rows["plain"]  # the non-contrast refusal: tubetree's exit 9 and its message
assert p["status"] == "failed" and p["exit"] == "9", p
assert "no arterial contrast" in p["message"] and p["quads"] == "", p
PY
for f in surface.vtp surface-seg.dcm preview.png report.json status.json tubetree.log; do
  [ -s "out/ct/$f" ] || fail "out/ct/$f missing"
done
[ -s out/broken/tubetree.log ] && [ ! -e out/broken/surface.vtp ] || fail "out/broken/"
html=out/index.html
grep -q 'src="ct/preview.png"' $html && grep -q 'src="tree/preview.png"' $html || fail "gallery previews"
grep -q 'no DICOM images' $html && grep -q 'no arterial contrast' $html || fail "gallery: the failures' messages"
[ ! -e out/plain/surface.vtp ] || fail "out/plain/ has a surface"
grep -q 'http' $html && fail "gallery must not load anything from the network"

"${call[@]}" > run2.log 2>&1 || { cat run2.log; fail "the rerun failed"; }
grep -q 'Nothing to be done' run2.log || { cat run2.log; fail "the rerun did something"; }

# an interrupted cohort leaves a study without status.json (and no table yet): the rerun
# does that study only
before=$(stat -c %Y.%y out/ct/status.json out/broken/status.json out/plain/status.json)
rm out/tree/status.json out/cohort.csv out/index.html
"${call[@]}" > run3.log 2>&1 || { cat run3.log; fail "the rerun after an interruption failed"; }
grep -Eq '^study +1 ' run3.log || { cat run3.log; fail "the rerun should run exactly 1 study"; }
[ -s out/tree/status.json ] || fail "out/tree/status.json not redone"
[ "$before" = "$(stat -c %Y.%y out/ct/status.json out/broken/status.json out/plain/status.json)" ] || fail "finished studies were redone"
echo "cohort: 2 ok, 2 failed (no DICOM, no contrast), gallery, rerun: nothing to be done, after an interruption: only the missing study"
