#!/usr/bin/env bash
# Orthanc with libtubetree_orthanc.so (AutoRun) on a free loopback port and a temporary
# storage folder, in a network namespace of its own (only the loopback interface exists
# there).  Uploads the phantom CT study through POST /instances, waits for the plugin's
# job, and checks that the study now holds a Surface Segmentation and a labelmap SEG, both
# referencing the CT's Frame of Reference; then a by-hand job on that SEG series, an MR
# series under AutoRun and a CT without contrast (its own study) must fail with their
# messages while Orthanc keeps serving.  Orthanc is stopped at the end.
#   orthanc_test.sh TUBETREE PLUGIN WORKDIR
set -euo pipefail
tubetree=$1 plugin=$2 work=$3
if [ -z "${TT_IN_NETNS:-}" ]; then
  for p in Orthanc curl unshare ip dcmodify; do
    command -v $p >/dev/null || PATH=$PATH:/usr/sbin command -v $p >/dev/null || {
      echo "skipped: $p is not installed (bash apps/install-deps.sh)"; exit 77; }
  done
  unshare -n true 2>/dev/null || { echo "skipped: no network namespace (unshare -n) for a loopback-only Orthanc"; exit 77; }
  export TT_IN_NETNS=1
  exec unshare -n bash -c 'ip link set lo up && exec bash "$0" "$@"' "$0" "$@"
fi
export PATH=$PATH:/usr/sbin
# Debian's interpreter: a python3 shim earlier on PATH can take seconds per start
py=/usr/bin/python3; [ -x "$py" ] || py=python3
rm -rf "$work" && mkdir -p "$work"/{db,tmp} && cd "$work"
fail() { echo "FAIL: $*" >&2; tail -30 orthanc.log >&2 || true; exit 1; }
port=$("$py" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
url=http://127.0.0.1:$port
cat > orthanc.json <<CFG
{
  "Name": "tubetree-test", "HttpPort": $port, "DicomServerEnabled": false,
  "RemoteAccessAllowed": false, "AuthenticationEnabled": false,
  "StorageDirectory": "$work/db", "IndexDirectory": "$work/db", "StableAge": 2,
  "Plugins": ["$plugin"],
  "Tubetree": {"AutoRun": true, "Level": 1, "Options": "--threads 2", "Threads": 1,
               "WorkDirectory": "$work/tmp"}
}
CFG
Orthanc orthanc.json > orthanc.log 2>&1 &
orthanc=$!
trap 'kill $orthanc 2>/dev/null; wait $orthanc 2>/dev/null || true' EXIT
for _ in $(seq 100); do curl -sf "$url/system" >/dev/null && break; sleep 0.2; done
curl -sf "$url/system" >/dev/null || fail "Orthanc did not answer on $url"
grep -q 'tubetree: AutoRun on' orthanc.log || fail "the plugin did not load"

"$tubetree" phantom -o phantom --size 120,120,96 -q >/dev/null
for f in phantom/dicom/*.dcm; do
  curl -sf -X POST "$url/instances" --data-binary @"$f" >/dev/null || fail "POST /instances $f"
done
json() { "$py" -c "import json,sys; d=json.load(sys.stdin); print(eval(sys.argv[1]))" "$1"; }
study=$(curl -sf "$url/studies" | json 'd[0]')
ct=$(curl -sf "$url/studies/$study" | json 'd["Series"][0]')
ct_for=$(curl -sf "$url/instances/$(curl -sf "$url/series/$ct" | json 'd["Instances"][0]')/tags?simplify" \
         | json 'd["FrameOfReferenceUID"]')
echo "orthanc: [${SECONDS}s] study $study, CT series $ct, frame of reference $ct_for"

# wait for the AutoRun job of the CT series
wait_job() { # series -> the job's JSON once done/failed
  for _ in $(seq 300); do
    j=$(curl -sf "$url/tubetree/jobs" | "$py" -c "
import json, sys
js = [j for j in json.load(sys.stdin) if j['Series'] == sys.argv[1] and j['State'] in ('done', 'failed', 'skipped')]
print(json.dumps(js[-1]) if js else '')" "$1")
    [ -n "$j" ] && { echo "$j"; return 0; }
    sleep 0.5
  done
  return 1
}
job=$(wait_job "$ct") || fail "no finished job for the CT series"
echo "orthanc: [${SECONDS}s] job $job"
[ "$(json 'd["State"]' <<<"$job")" = done ] || fail "the CT job did not succeed: $job"
id=$(json 'd["ID"]' <<<"$job")
curl -sf "$url/tubetree/jobs/$id" | grep -q '"State":[[:space:]]*"done"' || fail "GET /tubetree/jobs/$id"

# the study now holds a Surface Segmentation series on the CT's frame of reference
seg=$(json 'd["OutputSeries"]' <<<"$job")
curl -sf "$url/studies/$study" | json 'd["Series"]' | grep -q "$seg" || fail "the SEG is not in the study"
inst=$(curl -sf "$url/series/$seg" | json 'd["Instances"][0]')
tags=$(curl -sf "$url/instances/$inst/tags?simplify")
[ "$(json 'd["SOPClassUID"]' <<<"$tags")" = 1.2.840.10008.5.1.4.1.1.66.5 ] || fail "not a Surface Segmentation"
[ "$(json 'd["FrameOfReferenceUID"]' <<<"$tags")" = "$ct_for" ] || fail "another frame of reference"
[ "$(json 'd["StudyInstanceUID"]' <<<"$tags")" = "$(json 'd["StudyInstanceUID"]' <<<"$(curl -sf "$url/instances/$(curl -sf "$url/series/$ct" | json 'd["Instances"][0]')/tags?simplify")")" ] \
  || fail "another study"
echo "orthanc: [${SECONDS}s] Surface Segmentation $inst in series $seg, frame of reference $ct_for"
# ... and the labelmap SEG beside it: every stored instance, by SOP class
ct_study_uid=$(json 'd["StudyInstanceUID"]' <<<"$tags")
classes=""
for i in $(json '" ".join(d["OutputInstances"])' <<<"$job"); do
  t=$(curl -sf "$url/instances/$i/tags?simplify") || fail "GET /instances/$i/tags"
  [ "$(json 'd["FrameOfReferenceUID"]' <<<"$t")" = "$ct_for" ] || fail "instance $i: another frame of reference"
  [ "$(json 'd["StudyInstanceUID"]' <<<"$t")" = "$ct_study_uid" ] || fail "instance $i: another study"
  curl -sf "$url/studies/$study" | json 'd["Series"]' | grep -q "$(curl -sf "$url/instances/$i" | json 'd["ParentSeries"]')" \
    || fail "instance $i is not in the study"
  classes="$classes $(json 'd["SOPClassUID"]' <<<"$t")"
done
[ "$(tr ' ' '\n' <<<"$classes" | sed '/^$/d' | sort | tr '\n' ' ')" = "1.2.840.10008.5.1.4.1.1.66.4 1.2.840.10008.5.1.4.1.1.66.5 " ] \
  || fail "stored SOP classes:$classes (a labelmap SEG ...66.4 and a Surface Segmentation ...66.5 expected)"
echo "orthanc: [${SECONDS}s] labelmap SEG stored beside it"
# the SEG series itself is no image: AutoRun skips it
sj=$(wait_job "$seg") || fail "no AutoRun entry for the SEG series"
[ "$(json 'd["State"]' <<<"$sj")" = skipped ] || fail "AutoRun on the SEG series: $sj"

# failures: a by-hand job on the SEG series (no images), an MR series under AutoRun
curl -sf -X POST "$url/tubetree/series/$seg" >/dev/null || fail "POST /tubetree/series/$seg"
code=$(curl -s -o /dev/null -w '%{http_code}' -X POST "$url/tubetree/series/nosuchseries")
[ "$code" = 404 ] || fail "POST for an unknown series answered $code"
mkdir mr && cp phantom/dicom/IM000[1-8].dcm mr/
dcmodify -q -nb -m Modality=MR -m SeriesInstanceUID=2.25.1234567 -m SOPInstanceUID=2.25.99 mr/IM0001.dcm
for f in mr/IM0001.dcm; do curl -sf -X POST "$url/instances" --data-binary @"$f" >/dev/null; done
mr=$(curl -sf "$url/studies/$study" | "$py" -c "
import json, sys, urllib.request
for s in json.load(sys.stdin)['Series']:
    m = json.load(urllib.request.urlopen('$url/series/' + s))['MainDicomTags'].get('Modality')
    if m == 'MR': print(s)")
[ -n "$mr" ] || fail "the MR series was not stored"
# a CT without contrast, a study of its own: AutoRun refuses it (tubetree's message)
"$tubetree" phantom -o plain --kind ct-plain --random-seed 5 --size 120,120,96 -q >/dev/null
for f in plain/dicom/*.dcm; do
  curl -sf -X POST "$url/instances" --data-binary @"$f" >/dev/null || fail "POST /instances $f"
done
plain_study=$(curl -sf "$url/studies" | "$py" -c "
import json, sys; print(' '.join(s for s in json.load(sys.stdin) if s != sys.argv[1]))" "$study")
[ "$(wc -w <<<"$plain_study")" = 1 ] || fail "the non-contrast CT is not a study of its own: $plain_study"
plain=$(curl -sf "$url/studies/$plain_study" | json 'd["Series"][0]')
for _ in $(seq 200); do
  jobs=$(curl -sf "$url/tubetree/jobs")
  "$py" -c "
import json, sys
js = json.loads(sys.argv[1])
done = [j for j in js if j['State'] in ('queued', 'running')]
sys.exit(1 if done or not all(any(j['Series'] == s for j in js) for s in sys.argv[2:]) else 0)" \
    "$jobs" "$mr" "$plain" && break
  sleep 0.5
done
"$py" - "$jobs" "$seg" "$mr" "$plain" <<'PY' || fail "the failed jobs: $jobs"
import json, sys
js, seg, mr, plain = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
nc = [j for j in js if j["Series"] == plain][-1]
assert nc["State"] == "failed" and nc["AutoRun"] and "no arterial contrast" in nc["Message"], nc
assert not nc.get("OutputInstances"), nc
print("orthanc: the non-contrast CT failed as expected:", nc["Message"])
hand = [j for j in js if j["Series"] == seg and not j["AutoRun"]][-1]
assert hand["State"] == "failed" and hand["Message"], hand
auto = [j for j in js if j["Series"] == mr][-1]
assert auto["State"] == "failed" and "MR" in auto["Message"] and "CT" in auto["Message"], auto
print("orthanc: failed as expected:", hand["Message"], "|", auto["Message"])
PY
curl -sf "$url/system" >/dev/null || fail "Orthanc stopped serving"
[ -z "$(ls -A tmp)" ] || fail "the plugin left temporary files: $(ls tmp)"
echo "orthanc: [${SECONDS}s] ok"
