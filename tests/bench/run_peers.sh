#!/usr/bin/env bash
# Side-by-side benchmarks of issue 8: tubetree against the tools users would
# otherwise pick, on the same inputs, on this machine, in one run.  Prints a
# markdown table and writes it to tests/bench/results.md (with the machine).
#   bash tests/bench/run_peers.sh [BUILD_DIR]      (or: cmake --build B --target bench)
# Sections: mesher scaling (bench_mesher, bench_subdivide); peers on the same
# trees (implicit grid + vtkFlyingEdges3D at r_min/2 and r_min/4, vtkTubeFilter
# per segment, Blender Skin + Subdivision Surface, tubetree mesh --level 2);
# peers on the same volumes (threshold + vtkFlyingEdges3D + vtkWindowedSinc =
# 3D Slicer's segment-and-contour route, against tubetree run).
# Environment (defaults in brackets):
#   TT_BENCH_RUNS [3]            timed runs per measurement (the median is shown)
#   TT_BENCH_TREES [100 300 1000 10000]  slabs of the random peer trees
#   TT_BENCH_MAX_SLABS [1e7]     largest tree of the mesher scaling
#   TT_BENCH_L2_MAX_SLABS [1e6]  largest tree of the level-2 scaling
#   TT_BENCH_TIMEOUT [900]       seconds per peer run / check before giving up
#   TT_BENCH_MAX_VOXELS [3e8]    largest grid of the implicit route (4 bytes a voxel)
#   TT_BENCH_HU ["200 700"]      threshold window of the volume peer
#   TT_BENCH_SECTIONS [scaling trees volumes]
#   TT_BENCH_RESULTS [tests/bench/results.md]
#   TT_SHARED_DATA [../shared/data]  centerlines and chest CTA (skipped when absent)
# Figures only: never part of the test suite.  Times are process wall times
# (input read and output write included) except Blender's: its in-script time
# (read, Skin + Subdivision Surface; start-up (~2 s) and the OBJ export excluded).
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
B=$(cd "${1:-$root/build}" && pwd) || exit 2
bin=$B/bin
RUNS=${TT_BENCH_RUNS:-3}
TREES=${TT_BENCH_TREES:-"100 300 1000 10000"}
MAXS=${TT_BENCH_MAX_SLABS:-1e7}
L2MAX=${TT_BENCH_L2_MAX_SLABS:-1e6}
TMO=${TT_BENCH_TIMEOUT:-900}
MAXVOX=${TT_BENCH_MAX_VOXELS:-3e8}
HU=${TT_BENCH_HU:-"200 700"}
SECTIONS=${TT_BENCH_SECTIONS:-"scaling trees volumes"}
OUT=${TT_BENCH_RESULTS:-$here/results.md}
data=${TT_SHARED_DATA:-$root/../shared/data}
for p in tubetree bench_mesher bench_subdivide peer_implicit peer_tubes peer_volume bench_tree \
         bench_distance; do
  [ -x "$bin/$p" ] || { echo "run_peers: $bin/$p not found (cmake --build $B --target bench)" >&2; exit 2; }
done
work=$(mktemp -d "${TMPDIR:-/tmp}/run_peers.XXXXXX")
trap 'rm -rf "$work"' EXIT
md=$work/results.md
: > "$md"
say() { printf '%s\n' "$*" | tee -a "$md"; }
has() { case " $SECTIONS " in *" $1 "*) return 0 ;; esac; return 1; }

# wall CMD...: run quietly (stdout -> $work/last.out), print its wall seconds
wall() {
  local t0 t1 rc
  t0=$(date +%s.%N)
  timeout "$TMO" "$@" > "$work/last.out" 2> "$work/last.err"
  rc=$?
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }'
  return $rc
}
median() { printf '%s\n' "$@" | sort -g | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
kv() { grep -o "$1=[^ ]*" "$2" | head -1 | cut -d= -f2; }         # key=value
jget() { grep -o "\"$1\":[^,}]*" "$2" | head -1 | sed 's/.*:[[:space:]]*//'; }  # JSON scalar
calc() { awk "BEGIN { printf \"$1\", $2 }"; }

# ---------------------------------------------------------------- machine
load0=$(cut -d' ' -f1-3 /proc/loadavg)
cpu=$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')
say "# tubetree side-by-side benchmarks"
say ""
say "Run $(date -u '+%Y-%m-%d %H:%M UTC') by \`tests/bench/run_peers.sh\` (\`cmake --build BUILD --target bench\`),"
say "commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown), $(nproc) CPUs ($cpu), $(free -g | awk '/Mem:/ { print $2 }') GB RAM,"
say "load average at start $load0. Times are medians of $RUNS runs; \"x tt\" is the time divided by"
say "tubetree's median on the same input in the same run (> 1: slower than tubetree)."
say ""

# ---------------------------------------------------------------- scaling
if has scaling; then
  say "## Mesher scaling (random trees, one thread)"
  say ""
  say "Base mesh: \`bench_mesher $MAXS 20261214 dfs\` (tt_tile, median wall and CPU ns per slab, peak bytes"
  say "per slab of the tree plus everything tt_tile allocates). Level 2: \`bench_subdivide 4S 2\`"
  say "(Catmull-Clark level 2 of a 4S-quad base of bent tubes, warm heap; peak RSS of the process)."
  say ""
  say "| slabs | base quads | base ns/slab (wall) | base ns/slab (CPU) | base bytes/slab | level-2 quads | level-2 ns/slab | level-2 peak MB |"
  say "|---:|---:|---:|---:|---:|---:|---:|---:|"
  nice -n 5 "$bin/bench_mesher" "$MAXS" 20261214 dfs > "$work/mesher.txt" 2>&1
  while read -r order S seg quads visits runs cold wns cns usr sys mps bps tbps; do
    [ "$order" = dfs ] || continue
    l2q=-; l2ns=-; l2mb=-
    # level 2 keeps ~12.7 kB per slab (16 x 4S quads with points and normals): skip
    # sizes that would take more than half of the memory available now
    avail=$(awk '/MemAvailable/ { print int($2 / 1024) }' /proc/meminfo)
    need=$(calc "%.0f" "$S * 0.0127")
    if awk -v s="$S" -v m="$L2MAX" 'BEGIN { exit !(s <= m * 1.0001) }' &&
       [ "$need" -gt $((avail / 2)) ]; then
      l2q="skipped: needs ~$need MB, $avail MB available"
    elif awk -v s="$S" -v m="$L2MAX" 'BEGIN { exit !(s <= m * 1.0001) }'; then
      if nice -n 5 timeout "$TMO" "$bin/bench_subdivide" $((4 * S)) 2 0 none 2 > "$work/sub.txt" 2>&1; then
        l2q=$(sed -n 's/.*level 2: \([0-9]*\) quads.*/\1/p' "$work/sub.txt")
        l2ns=$(calc "%.0f" "$(sed -n 's/.*total \([0-9.]*\) s.*/\1/p' "$work/sub.txt") * 1e9 / $S")
        l2mb=$(sed -n 's/.*peak RSS \([0-9]*\) MB.*/\1/p' "$work/sub.txt")
      else
        l2q="failed/timeout"
      fi
    fi
    say "| $S | $quads | $wns | $cns | $bps | $l2q | $l2ns | $l2mb |"
  done < "$work/mesher.txt"
  say ""
  grep '^# dfs: cpu ns/slab' "$work/mesher.txt" | sed 's/^# dfs: /Linear growth: base mesh /' | while read -r l; do say "$l"; done
  say ""
fi

# ---------------------------------------------------------------- peers on trees
blender_ok=0
if has trees; then
  if ! command -v blender > /dev/null && [ "$(id -u)" = 0 ] && [ "${TT_BENCH_INSTALL:-1}" = 1 ]; then
    echo "run_peers: installing blender (Debian) ..." >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends blender > "$work/apt.log" 2>&1 ||
      echo "run_peers: apt-get install blender failed (see below); Blender skipped" >&2
  fi
  command -v blender > /dev/null && blender_ok=1
fi

tt_med=
# row LABEL TREE.swc|- TRUTH.swc|- METHOD OUTFILE MODE CMD...: time, check, distance
row() {
  local lbl=$1 truth=$2 meth=$3 out=$4 mode=$5
  shift 5
  local times=() t rc i
  for ((i = 0; i < RUNS; i++)); do
    rm -f "$out"
    t=$(wall nice -n 5 "$@"); rc=$?
    if [ $rc -eq 3 ]; then say "| $lbl | $meth | $(head -c 150 "$work/last.out") ||||||"; return; fi
    if [ $rc -eq 124 ]; then say "| $lbl | $meth | timeout (> $TMO s) ||||||"; return; fi
    if [ $rc -ne 0 ] || [ ! -s "$out" ]; then
      say "| $lbl | $meth | failed (exit $rc): $(tail -c 150 "$work/last.err" | tr '\n|' '  ') ||||||"; return
    fi
    [ "$mode" = blender ] && t=$(grep -o 'model_s=[0-9.]*' "$work/last.out" | cut -d= -f2)
    times+=("$t")
  done
  local med ratio tris closed man si dist mean p95
  med=$(median "${times[@]}")
  [ "$mode" = tubetree ] && tt_med=$med
  ratio=-
  [ -n "$tt_med" ] && ratio=$(calc "%.2f" "$med / $tt_med")
  if timeout "$TMO" nice -n 5 "$bin/tubetree" check --self-intersections "$out" > "$work/check.json" 2> "$work/check.err" ||
     [ -s "$work/check.json" ]; then
    tris=$(( $(jget faces "$work/check.json") * ($(jget face_size "$work/check.json") == 4 ? 2 : 1) ))
    closed=$(jget closed "$work/check.json"); man=$(jget manifold "$work/check.json")
    si=$(jget self_intersections "$work/check.json")
    local be nme nmv dg cc
    be=$(jget boundary_edges "$work/check.json"); nme=$(jget nonmanifold_edges "$work/check.json")
    nmv=$(jget nonmanifold_vertices "$work/check.json"); dg=$(jget degenerate_faces "$work/check.json")
    cc=$(jget components "$work/check.json")
    man="closed $closed, manifold $man ($be boundary, $nme+$nmv non-manifold edges+vertices, $dg degenerate faces; $cc components)"
  else
    tris=?; man="check failed/timeout"; si=?
  fi
  # CGAL's exact count beside tubetree's own (tests/cgal/cgal_selfint: pairs with
  # quads split 0-2 / 1-3; "-" where the tool is not built)
  local cg=-
  if [ -x "$bin/cgal_selfint" ] && "$bin/bench_tree" obj "$out" "$work/cgal.obj" > /dev/null 2>&1; then
    cg=$(timeout "$TMO" nice -n 5 "$bin/cgal_selfint" "$work/cgal.obj" 2> /dev/null |
         awk '{ print ($5 == $7) ? $5 : $5 " / " $7 }')
    [ -n "$cg" ] || cg="failed/timeout"
  fi
  mean=-; p95=-
  if [ "$truth" != - ] && timeout "$TMO" "$bin/bench_distance" "$out" "$truth" > "$work/dist.txt" 2>&1; then
    mean=$(calc "%.2f" "$(kv mean "$work/dist.txt") * 100"); p95=$(calc "%.2f" "$(kv p95 "$work/dist.txt") * 100")
    local sm; sm=$(calc "%+.2f" "$(kv signed_mean "$work/dist.txt") * 100")
    mean="$mean ($sm)"
  fi
  say "| $lbl | $meth | $med | $ratio | $tris | $man | $si | $cg | $mean | $p95 |"
}

if has trees; then
  say "## Peers on the same trees"
  say ""
  say "Trees: \`tt_tree_random\` (default options, seed 1) and SimVascular centerlines (cm -> mm), as SWC."
  say "tubetree: \`tubetree mesh T.swc -o S.ply --level 2 --caps\` (default prepare + radius-exact fit;"
say "with \`--fit none\`: plain Catmull-Clark of the radius-true base mesh)."
  say "Implicit: round-cone distances sampled in a box around each slab (C), vtkFlyingEdges3D at 0;"
say "grids above $MAXVOX voxels are skipped (the dense grid over the tree's bounding box is the limit)."
  say "vtkTubeFilter: one polyline per segment, 16 sides, no caps. Blender 3.4: Skin (no X symmetry,"
  say "one root) + Subdivision Surface level 2.  Checks: \`tubetree check --self-intersections\`"
  say "(intersecting face pairs); CGAL pairs: \`cgal_selfint\` (CGAL's exact self_intersections on the written"
  say "file as OBJ, quads split 0-2 / 1-3, one figure when both agree); distance: |d|/r of the vertices to the input tree's ideal surface"
  say "(union of round cones), r = radius of the closest cone, in % (mean (signed mean), p95)."
  say ""
  say "| tree | method | time s | x tt | triangles | closed 2-manifold | self-isect | CGAL pairs | dist mean % | dist p95 % |"
  say "|---|---|---:|---:|---:|---|---:|---:|---:|---:|"
  trees=()
  for S in $TREES; do
    "$bin/bench_tree" random "$S" 1 "$work/random-$S.swc" > "$work/tree.txt" && trees+=("random-$S")
  done
  for f in "$data"/centerlines/*.vtp; do
    [ -f "$f" ] || continue
    n=$(basename "$f" .vtp)
    "$bin/bench_tree" convert "$f" 10 "$work/$n.swc" > "$work/tree.txt" 2>&1 && trees+=("$n") ||
      say "| $n | (not read: $(head -c 120 "$work/tree.txt")) ||||||||"
  done
  [ -d "$data/centerlines" ] || echo "run_peers: no $data/centerlines: SimVascular trees skipped" >&2
  for n in "${trees[@]}"; do
    swc=$work/$n.swc
    info=$("$bin/bench_tree" convert "$swc" 1 "$work/tmp.swc")
    lbl="$n ($(kv slabs <(echo "$info")) slabs, r $(kv r_min <(echo "$info"))-$(kv r_max <(echo "$info")) mm)"
    tt_med=
    row "$lbl" "$swc" "tubetree level 2" "$work/tt.ply" tubetree \
      "$bin/tubetree" mesh "$swc" -o "$work/tt.ply" --level 2 --caps --quiet
    row "$lbl" "$swc" "tubetree level 2 --fit none" "$work/ttnf.ply" plain \
      "$bin/tubetree" mesh "$swc" -o "$work/ttnf.ply" --level 2 --caps --fit none --quiet
    if v=$(nice -n 5 timeout "$TMO" "$bin/peer_implicit" "$swc" 2 "$work/verify.ply" "$MAXVOX" verify | grep '^verify'); then
      echo "- $n, implicit r_min/2 grid against tt_ideal_distance: ${v#verify: }" >> "$work/notes.txt"
    fi
    row "$lbl" "$swc" "implicit r_min/2" "$work/imp2.ply" plain "$bin/peer_implicit" "$swc" 2 "$work/imp2.ply" "$MAXVOX"
    row "$lbl" "$swc" "implicit r_min/4" "$work/imp4.ply" plain "$bin/peer_implicit" "$swc" 4 "$work/imp4.ply" "$MAXVOX"
    row "$lbl" "$swc" "vtkTubeFilter" "$work/tube.ply" plain "$bin/peer_tubes" "$swc" 16 "$work/tube.ply"
    if [ $blender_ok = 1 ]; then
      row "$lbl" "$swc" "Blender Skin+Subsurf 2" "$work/blender.obj" blender \
        blender -b --factory-startup --python "$here/peer_blender.py" -- "$swc" "$work/blender.obj" 2
    else
      say "| $lbl | Blender | skipped: blender not installed (apt-get install blender) ||||||"
    fi
  done
  say ""
  if [ -s "$work/notes.txt" ]; then
    say "Harness check (the sampler's round-cone distances against the exact union, tt_ideal):"
    while read -r l; do say "$l"; done < "$work/notes.txt"
    say ""
  fi
fi

# ---------------------------------------------------------------- peers on volumes
if has volumes; then
  say "## Peers on the same volumes"
  say ""
  say "tubetree: \`tubetree run CT -o DIR\` (read, extract, prepare, tile, subdivide, export: surface.vtp and"
  say "the rest of its outputs). Slicer route: threshold $HU HU, largest island, vtkFlyingEdges3D +"
  say "vtkWindowedSincPolyDataFilter (20 iterations, pass band 0.01 = Slicer's smoothing 0.5), PLY."
  say "Distance (phantom only): to the ideal surface of the phantom's true tree; the row in"
say "parentheses meshes the true tree itself (the mesher alone, without extraction)."
  say ""
  say "| volume | method | time s | x tt | triangles | closed 2-manifold | self-isect | CGAL pairs | dist mean % | dist p95 % |"
  say "|---|---|---:|---:|---:|---|---:|---:|---:|---:|"
  vols=()
  if "$bin/tubetree" phantom -o "$work/phantom" --quiet > /dev/null 2> "$work/phantom.err"; then
    vols+=("phantom|$work/phantom/dicom|$work/phantom/truth.swc")
  else
    say "| phantom | (tubetree phantom failed: $(tail -c 150 "$work/phantom.err")) ||||||||"
  fi
  if [ -f "$data/chest-cta/ct.nii.gz" ]; then vols+=("chest CTA (NIfTI)|$data/chest-cta/ct.nii.gz|-")
  elif [ -d "$data/chest-cta/dicom" ]; then vols+=("chest CTA (DICOM)|$data/chest-cta/dicom|-")
  else echo "run_peers: no chest CTA in $data/chest-cta: skipped" >&2; fi
  for v in "${vols[@]}"; do
    IFS='|' read -r name input truth <<< "$v"
    tt_med=
    row "$name" "$truth" "tubetree run" "$work/run/surface.vtp" tubetree \
      "$bin/tubetree" run "$input" -o "$work/run" --force --quiet
    if [ "$truth" != - ]; then  # the mesher alone on the true tree: what extraction costs
      row "$name" "$truth" "(tubetree mesh of the true tree)" "$work/truth.ply" plain \
        "$bin/tubetree" mesh "$truth" -o "$work/truth.ply" --level 2 --caps --quiet
    fi
    # shellcheck disable=SC2086
    row "$name" "$truth" "threshold+FlyingEdges+WindowedSinc" "$work/slicer.ply" plain \
      "$bin/peer_volume" "$input" $HU "$work/slicer.ply"
  done
  say ""
fi

load1=$(cut -d' ' -f1-3 /proc/loadavg)
say "Load average at the end $load1 on $(nproc) CPUs$(awk -v l="${load0%% *}" -v n="$(nproc)" \
  'BEGIN { if (l > n) printf ": the machine was loaded by other work during this run, so wall times are inflated and noisy (the ratios, measured side by side, are the figures to compare)" }')."
cp "$md" "$OUT.tmp.$$" && mv "$OUT.tmp.$$" "$OUT"
echo "run_peers: wrote $OUT" >&2
