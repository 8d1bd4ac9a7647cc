#!/usr/bin/env bash
# The CLI under valgrind memcheck (issue 7): mesh, check and run on a small
# phantom must show no invalid access, no use of uninitialised values and no
# leak of our own (third-party singletons: tests/valgrind.supp).
#   tests/valgrind.sh TUBETREE_BINARY [WORKDIR]
set -euo pipefail
bin="$1"
here="$(cd "$(dirname "$0")" && pwd)"
work="${2:-$(mktemp -d)}"
mkdir -p "$work"
vg=(valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect
    --show-leak-kinds=definite,indirect --suppressions="$here/valgrind.supp" --num-callers=30)
step() { echo "== valgrind: tubetree $*" >&2; "${vg[@]}" "$bin" "$@"; }
# the phantom itself is not under valgrind (only the commands the brief names)
"$bin" phantom -o "$work/ph" --size 48,48,40 --spacing 0.8,0.8,0.8 --root-radius 3 \
  --min-radius 1 --max-segments 4 -q --force
step mesh "$here/data/swc/y_bifurcation.swc" -o "$work/y.ply" --level 2 -q
step check "$work/y.ply"
step check "$here/data/mesh/broken_truncated.ply" && exit 1 || test $? -ne 99
step run "$work/ph/dicom" -o "$work/out" --level 1 --force -q
echo "valgrind: clean" >&2
