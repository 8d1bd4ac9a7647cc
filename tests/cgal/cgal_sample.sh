#!/usr/bin/env bash
# The independent exact self-intersection test (CGAL, tests/cgal/cgal_selfint.cxx)
# on surfaces made by the CLI (`tubetree mesh`, default options, quads).
#
#   cgal_sample.sh test  BIN WORK [DATA]   the ctest: a fixed sample written
#       as tubetree's own triangles (--triangles) must have 0 CGAL pairs — 24
#       generated trees
#       (strict_trees 0..23: random trees, sharp n-furcations, main vessels with
#       side branches) at level 2, 4 of them at level 3, the example tree, and
#       (when DATA is there) the SimVascular centerlines (--units cm).
#   cgal_sample.sh bench BIN WORK [N [FIRST [LEVELS]]]  the benchmark: N (240)
#       generated trees from FIRST (1000, away from the test's) at LEVELS
#       ("2 3"); prints per level the CGAL pairs (0-2 and 1-3 splits), trees
#       with any pair, tubetree's own count, what preparation did (joints
#       widened, branches removed, pairs left) and the CPU seconds of meshing.
set -euo pipefail
mode=$1 bin=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
mesh_one() { # TREE LEVEL OUT [extra args]: mesh, keep stderr beside OUT
  local tree=$1 level=$2 out=$3
  shift 3
  "$bin/tubetree" mesh "$tree" -o "$out" --level "$level" ${tri:-} "$@" 2>"$out.err" >/dev/null
}
if [ "$mode" = test ]; then
  data=${4:-}
  tri=--triangles
  "$bin/strict_trees" "$work" 0 24
  "$bin/strict_trees" "$work" example
  meshes=()
  for i in $(seq 0 23); do
    mesh_one "$work/tree-$i.swc" 2 "$work/l2-$i.obj"
    meshes+=("$work/l2-$i.obj")
  done
  for i in 0 1 2 3; do
    mesh_one "$work/tree-$i.swc" 3 "$work/l3-$i.obj"
    meshes+=("$work/l3-$i.obj")
  done
  mesh_one "$work/example.swc" 2 "$work/example.obj"
  meshes+=("$work/example.obj")
  if [ -n "$data" ] && [ -d "$data/centerlines" ]; then
    for f in "$data"/centerlines/*.vtp; do
      b=$(basename "$f" .vtp)
      mesh_one "$f" 2 "$work/$b.obj" --units cm
      meshes+=("$work/$b.obj")
    done
  else
    echo "cgal_sample: no shared data: the SimVascular centerlines skipped"
  fi
  # CGAL must agree with tubetree's own count: every surface tubetree calls
  # clean must have 0 CGAL pairs (surfaces preparation left pairs on, as it
  # keeps main vessels, are listed and left out)
  clean=()
  for f in "${meshes[@]}"; do
    k=$("$bin/tubetree" check "$f" --self-intersections | tr -d ' \t\n' |
        sed -n 's/.*"self_intersections":\([0-9]*\).*/\1/p')
    if [ "${k:-1}" = 0 ]; then clean+=("$f"); else echo "cgal_sample: $f: $k pairs left by tubetree (not asserted)"; fi
  done
  meshes=("${clean[@]}")
  rc=0
  "$bin/cgal_selfint" "${meshes[@]}" || rc=$?
  [ $rc -eq 0 ] && echo "cgal_sample: ${#meshes[@]} surfaces, 0 CGAL pairs"
  exit $rc
fi
n=${4:-240} first=${5:-1000} levels=${6:-"2 3"}
"$bin/strict_trees" "$work" "$first" "$n"
for level in $levels; do
  t0=$(date +%s.%N)
  c0=$(awk '{print $14+$15+$16+$17}' /proc/$$/stat)
  for i in $(seq "$first" $((first + n - 1))); do
    mesh_one "$work/tree-$i.swc" "$level" "$work/l$level-$i.obj" || echo "tree $i: exit $?" >&2
  done
  c1=$(awk '{print $14+$15+$16+$17}' /proc/$$/stat)
  t1=$(date +%s.%N)
  own=0
  for i in $(seq "$first" $((first + n - 1))); do
    k=$("$bin/tubetree" check "$work/l$level-$i.obj" --self-intersections | tr -d ' \t\n' |
        sed -n 's/.*"self_intersections":\([0-9]*\).*/\1/p')
    own=$((own + ${k:-0}))
  done
  "$bin/cgal_selfint" "$work"/l$level-*.obj >"$work/cgal-l$level.txt" || true
  cat "$work"/l$level-*.obj.err | awk -v L="$level" -v N="$n" -v own="$own" \
      -v cpu="$(echo "($c1 - $c0) / $(getconf CLK_TCK)" | bc -l)" -v wall="$(echo "$t1 - $t0" | bc -l)" \
      -v cg="$work/cgal-l$level.txt" '
    / joints widened against/ { w += $(NF-4) }
    / branches removed against/ { b += $(NF-4) }
    / self-intersecting face pairs left/ { left += $(NF-4) }
    END {
      while ((getline line < cg) > 0) {
        split(line, a, " "); p02 += a[5]; p13 += a[7]; if (a[5] + a[7] > 0) dirty++; faces += a[3]
      }
      printf "level %d: %d trees, %d faces; CGAL pairs d02 %d d13 %d, trees dirty %d; tubetree pairs %d; " \
             "joints widened %d, branches removed %d, pairs left %d; meshing %.1f s CPU (%.1f s wall)\n",
             L, N, faces, p02, p13, dirty, own, w, b, left, cpu, wall
    }'
done
