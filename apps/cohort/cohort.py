"""Workflow glue for apps/cohort/Snakefile: the study list, one study's run,
the cohort table and the gallery.  No pipeline logic here: every figure comes
from `tubetree run` (its exit status, its last message, its report.json).

    python3 cohort.py study ID OUTDIR TUBETREE THREADS INPUT SEED OPTIONS
    python3 cohort.py table OUT CSV HTML ID...
(SEED and OPTIONS may be empty; OPTIONS is one shell-quoted text, as in
--config options="--level 2 ...").
"""
import csv
import html
import json
import os
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import time

COLUMNS = ["id", "status", "exit", "message", "trees", "segments", "branches", "quads",
           "tube_p95", "joint_p95", "seconds", "peak_mb", "warnings"]
STATUS = "status.json"
LOG = "tubetree.log"
CENTERLINE_EXT = (".swc", ".vtp", ".tre")
ID_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


def read_studies(path):
    """[{id, input, seed}] from STUDIES.csv (header, columns id,input[,seed]).
    Relative inputs are taken relative to the CSV's folder."""
    base = os.path.dirname(os.path.abspath(path))
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no studies (a header line id,input[,seed] and one row per study)")
    missing = {"id", "input"} - set(rows[0].keys())
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(sorted(missing))}")
    studies, seen = [], set()
    for n, r in enumerate(rows, start=2):
        sid = (r.get("id") or "").strip()
        inp = (r.get("input") or "").strip()
        if not ID_RE.match(sid):
            raise ValueError(f"{path}: line {n}: id '{sid}' must be letters, digits, '.', '_' or '-'")
        if sid in seen:
            raise ValueError(f"{path}: line {n}: id '{sid}' appears twice")
        if not inp:
            raise ValueError(f"{path}: line {n}: study '{sid}' has no input")
        seen.add(sid)
        seed = re.sub(r"[\s;]+", ",", (r.get("seed") or "").strip()).strip(",")
        studies.append({"id": sid, "input": os.path.join(base, inp), "seed": seed})
    return studies


def input_size(path):
    """(bytes, files, newest mtime) of a file or a folder tree; zeros when absent."""
    try:
        st = os.stat(path)
    except OSError:
        return 0, 0, 0
    if not os.path.isdir(path):
        return st.st_size, 1, int(st.st_mtime)
    size, count, newest = 0, 0, int(st.st_mtime)
    for root, _dirs, files in os.walk(path):
        for name in files:
            try:
                s = os.stat(os.path.join(root, name))
            except OSError:
                continue
            size, count, newest = size + s.st_size, count + 1, max(newest, int(s.st_mtime))
    return size, count, newest


def signature(study):
    """What decides whether a study's recorded result still holds: its input
    (path, bytes, files, newest change) and its seed.  A rule parameter, so
    Snakemake reruns the study when it changes (rerun trigger "params")."""
    size, count, newest = input_size(study["input"])
    return f"{study['input']}|{size}|{count}|{newest}|{study['seed']}"


def resources(study, threads=None):
    """(threads, mem_mb) a study needs: centerline inputs skip the volume
    stages (one core, little memory); volumes take two cores (or `threads`)
    and memory from their size (a compressed file unpacks to ~4x its bytes)."""
    path = study["input"]
    if path.lower().endswith(CENTERLINE_EXT):
        return 1, 1024
    size = input_size(path)[0]
    if path.lower().endswith(".gz"):
        size *= 4
    return threads or 2, int(1024 + 40 * size / 2**20)


def _message(stderr, code):
    """The failure's message: tubetree's last non-warning line, without the
    'tubetree run: ' prefix."""
    lines = [l.strip() for l in stderr.splitlines() if l.strip()]
    errors = [l for l in lines if ": warning: " not in l and not l.startswith("tubetree: [")]
    text = errors[-1] if errors else (lines[-1] if lines else f"exit status {code}")
    return re.sub(r"^tubetree( run)?: ", "", text)


def _peak_mb(report, usage):
    peaks = [s.get("peak_rss_mb") for s in (report or {}).get("stages", [])]
    peaks = [p for p in peaks if isinstance(p, (int, float))]
    if peaks:
        return round(max(peaks), 1)
    return round(usage.ru_maxrss / 1024.0, 1)  # kB on Linux


def _clear(outdir):
    """Empty a study's folder (the workflow's own) before a new run."""
    for name in os.listdir(outdir):
        p = os.path.join(outdir, name)
        if name == LOG:
            continue
        if os.path.isdir(p) and not os.path.islink(p):
            shutil.rmtree(p)
        else:
            os.unlink(p)


def _write_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def run_study(sid, inp, outdir, tubetree, threads, seed, options):
    """Run `tubetree run` for one study into outdir and record the result in
    outdir/status.json.  A failed study is a result (exit 0 here); only an
    interruption (SIGINT/SIGTERM/SIGHUP) leaves no status, so that a rerun
    does the study again."""
    os.makedirs(outdir, exist_ok=True)
    _clear(outdir)
    result = os.path.join(outdir, ".result")
    cmd = [tubetree, "run", inp, "-o", result, "--force"]
    if seed:
        cmd += ["--seed", seed]
    if not any(o == "--threads" or o.startswith("--threads=") for o in options):
        cmd += ["--threads", str(threads)]
    cmd += options
    t0 = time.monotonic()
    with open(os.path.join(outdir, LOG), "w") as log:
        log.write("$ " + " ".join(shlex.quote(c) for c in cmd) + "\n")
        log.flush()
        try:
            p = subprocess.run(cmd, stdout=log, stderr=subprocess.PIPE, text=True, errors="replace")
            code, stderr = p.returncode, p.stderr
        except OSError as e:
            code, stderr = 127, f"cannot run {tubetree}: {e.strerror}"
        log.write(stderr)
    seconds = time.monotonic() - t0
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    if code < 0 and -code in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        return 128 - code  # interrupted: no status, the study stays to do
    report = None
    if code == 0:
        for name in os.listdir(result):
            os.replace(os.path.join(result, name), os.path.join(outdir, name))
        os.rmdir(result)
        with open(os.path.join(outdir, "report.json")) as f:
            report = json.load(f)
    elif os.path.isdir(result):
        shutil.rmtree(result)
    status = {
        "id": sid, "input": inp, "seed": seed, "options": options,
        "status": "ok" if code == 0 else "failed",
        "exit": code if code >= 0 else 128 - code,
        "message": "" if code == 0 else (_message(stderr, code) if code > 0
                                          else f"killed by signal {-code}"),
        "seconds": round(report["seconds"] if report and "seconds" in report else seconds, 3),
        "peak_mb": _peak_mb(report, usage),
        "warnings": len(report.get("warnings", [])) if report
        else sum(": warning: " in l for l in stderr.splitlines()),
    }
    _write_json(os.path.join(outdir, STATUS), status)
    return 0


def _get(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return ""
        d = d[k]
    return d


def _row(outdir, sid):
    with open(os.path.join(outdir, sid, STATUS)) as f:
        st = json.load(f)
    rep = {}
    if st["status"] == "ok":
        with open(os.path.join(outdir, sid, "report.json")) as f:
            rep = json.load(f)
    return {
        "id": sid, "status": st["status"], "exit": st["exit"], "message": st["message"],
        "trees": _get(rep, "tree", "prepared", "components"),
        "segments": _get(rep, "tree", "prepared", "segments"),
        "branches": _get(rep, "mesh", "base", "branches"),
        "quads": _get(rep, "mesh", "surface", "quads"),
        "tube_p95": _get(rep, "facts", "subdivide", "tube_p95"),
        "joint_p95": _get(rep, "facts", "subdivide", "joint_p95"),
        "seconds": st["seconds"], "peak_mb": st["peak_mb"], "warnings": st["warnings"],
    }


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def write_outputs(outdir, ids, csv_path, html_path):
    """OUT/cohort.csv (one row per study, COLUMNS) and OUT/index.html."""
    rows = [_row(outdir, sid) for sid in ids]
    tmp = csv_path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: _fmt(r[k]) for k in COLUMNS})
    os.replace(tmp, csv_path)
    tmp = html_path + ".tmp"
    with open(tmp, "w") as f:
        f.write(_gallery(rows))
    os.replace(tmp, html_path)


def _gallery(rows):
    e = html.escape
    ok = sum(r["status"] == "ok" for r in rows)
    out = ["<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>tubetree cohort</title>",
           "<style>body{font-family:sans-serif;margin:1em}"
           ".g{display:flex;flex-wrap:wrap;gap:1em}.c{border:1px solid #ccc;padding:.5em;width:330px}"
           ".c img{width:320px}.failed{background:#fee}.m{color:#a00;white-space:pre-wrap}"
           "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%}"
           "</style></head><body>",
           f"<h1>tubetree cohort</h1><p>{len(rows)} studies: {ok} ok, {len(rows) - ok} failed. "
           "Table: <a href=\"cohort.csv\">cohort.csv</a>.</p>"]
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        out.append("<h2>Failures</h2><table><tr><th>id</th><th>exit</th><th>message</th></tr>")
        for r in failed:
            out.append(f"<tr class=\"failed\"><td><a href=\"{e(r['id'])}/{LOG}\">{e(r['id'])}</a></td>"
                       f"<td>{r['exit']}</td><td class=\"m\">{e(r['message'])}</td></tr>")
        out.append("</table>")
    out.append("<h2>Studies</h2><div class=\"g\">")
    for r in rows:
        sid = e(r["id"])
        out.append(f"<div class=\"c {e(r['status'])}\"><b>{sid}</b> — {e(r['status'])}<br>")
        if r["status"] == "ok":
            out.append(f"<a href=\"{sid}/surface.vtp\"><img loading=\"lazy\" src=\"{sid}/preview.png\" "
                       f"alt=\"preview of {sid}\"></a><br>")
            out.append(f"{r['trees']} tree(s), {r['segments']} segments, {r['branches']} branches, "
                       f"{r['quads']} quads<br>tube p95 {_fmt(r['tube_p95'])} mm, joint p95 "
                       f"{_fmt(r['joint_p95'])} mm<br>")
        else:
            out.append(f"<div class=\"m\">exit {r['exit']}: {e(r['message'])}</div>")
        out.append(f"{_fmt(r['seconds'])} s, peak {_fmt(r['peak_mb'])} MB, {r['warnings']} warning(s), "
                   f"<a href=\"{sid}/{LOG}\">log</a></div>")
    out.append("</div></body></html>\n")
    return "\n".join(out)


def main(argv):
    if len(argv) == 9 and argv[1] == "study":
        sid, outdir, tubetree, threads, inp, seed, options = argv[2:]
        return run_study(sid, inp, outdir, tubetree, int(threads), seed, shlex.split(options))
    if len(argv) >= 5 and argv[1] == "table":
        write_outputs(argv[2], argv[5:], argv[3], argv[4])
        return 0
    raise SystemExit(__doc__)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
