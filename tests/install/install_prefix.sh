#!/usr/bin/env bash
# ctest install_prefix: `cmake --install BUILD --prefix PREFIX` into a fresh
# directory of the build tree, then what must be there: the program, the
# versioned shared library exporting exactly the public API, headers, the
# CMake package, the pkg-config file, the man page and the Python package.
#   install_prefix.sh BUILD_DIR PREFIX MAP_FILE DOCDIR SOURCE_DIR
# (DOCDIR: the configured CMAKE_INSTALL_FULL_DOCDIR, where the Slicer
# description's documentation-url points.)
set -euo pipefail
build=$1 prefix=$2 map=$3 docdir=$4 src=$5
fail() { echo "install_prefix: $*" >&2; exit 1; }
rm -rf "$prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
lib=$prefix/lib
for f in bin/tubetree lib/libtubetree.so.0 lib/libtubetree.so lib/libtt_vtkfilter.so.0 \
         include/tubetree/tubetree.h include/tubetree/mesher.h include/tubetree/extraction.h \
         include/tubetree/modules.h include/tubetree/pipeline.h \
         include/tubetree/vtkTubeTreeSurfaceFilter.h \
         lib/cmake/tubetree/tubetreeConfig.cmake lib/cmake/tubetree/tubetreeConfigVersion.cmake \
         lib/cmake/tubetree/tubetreeTargets.cmake lib/pkgconfig/tubetree.pc \
         share/man/man1/tubetree.1 lib/python3/dist-packages/tubetree/__init__.py \
         lib/python3/dist-packages/tubetree/_lib.py lib/python3/dist-packages/tubetree/_build.py \
         lib/cmake/tubetree/tubetreeVtkTargets.cmake share/doc/tubetree/README.md \
         share/doc/tubetree/docs/LICENSE.md; do
  [ -e "$prefix/$f" ] || fail "missing $f"
done
"$prefix/bin/tubetree" --version >/dev/null || fail "bin/tubetree --version failed"

# SONAMEs carry the major version.
for l in libtubetree libtt_vtkfilter; do
  soname=$(readelf -d "$lib/$l.so.0" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
  [ "$soname" = "$l.so.0" ] || fail "$l.so.0 has SONAME '$soname'"
done

# Exports: every public function, nothing else.
nm -D --defined-only "$lib/libtubetree.so.0" | awk '$2 ~ /^[TWDBRV]$/ {print $3}' \
  | sed 's/@.*//' | grep -vx 'TUBETREE_0' | sort -u > "$prefix.exports.txt"
n=$(wc -l < "$prefix.exports.txt")
bad=$(grep -v '^tt_' "$prefix.exports.txt" || true)
[ -z "$bad" ] || fail "non-tt_ symbols exported: $(echo $bad | head -c 300)"
bad=$(grep '_$' "$prefix.exports.txt" || true)
[ -z "$bad" ] || fail "private symbols (ending in _) exported: $(echo $bad | head -c 300)"
grep -o 'tt_[a-z0-9_]*;' "$map" | tr -d ';' | sort -u > "$prefix.declared.txt"
missing=$(comm -23 "$prefix.declared.txt" "$prefix.exports.txt")
[ -z "$missing" ] || fail "declared in the public headers but not exported: $missing"
extra=$(comm -13 "$prefix.declared.txt" "$prefix.exports.txt")
[ -z "$extra" ] || fail "exported but not declared in the public headers: $extra"
[ "$n" -ge 150 ] || fail "only $n functions exported"
bad=$(nm -D --defined-only "$lib/libtt_vtkfilter.so.0" | awk '{print $3}' | grep -E '^tt_' || true)
[ -z "$bad" ] || fail "libtt_vtkfilter exports tubetree internals: $(echo $bad | head -c 300)"

# The man page: renders without warnings, names every option of `run`.
warn=$(LC_ALL=C groff -man -ww -z "$prefix/share/man/man1/tubetree.1" 2>&1 || true)
[ -z "$warn" ] || fail "groff warnings in tubetree.1: $warn"
man=$(LC_ALL=C groff -man -Tascii -P-cbou "$prefix/share/man/man1/tubetree.1" 2>/dev/null)
for s in NAME SYNOPSIS DESCRIPTION COMMANDS OPTIONS "EXIT STATUS" FILES; do
  grep -q "^$s" <<<"$man" || fail "tubetree.1 has no $s section"
done
opts=$("$prefix/bin/tubetree" run --help | grep -oE '^ +(-[a-z], )?--(\[no-\])?[a-z][a-z0-9_-]*' \
       | sed -E 's/.*--(\[no-\])?//' | sort -u)
[ -n "$opts" ] || fail "no options read from tubetree run --help"
for o in $opts; do
  grep -qE -- "--(\[no-\])?$o\b" <<<"$man" || fail "tubetree.1 does not describe --$o"
done
# Documentation: the README and every docs/ page it names; the Slicer module's
# documentation-url is the README under the configured prefix; one license everywhere.
doc=$prefix/share/doc/tubetree
for f in $(grep -o 'docs/[A-Za-z0-9_.-]*\.md' "$src/README.md" | sort -u); do
  [ -e "$doc/$f" ] || fail "the README names $f, not installed under share/doc/tubetree"
done
xml=$("$prefix/bin/tubetree" --xml)
url=$(sed -n 's:.*<documentation-url>\(.*\)</documentation-url>.*:\1:p' <<<"$xml")
[ "$url" = "file://$docdir/README.md" ] || fail "documentation-url '$url', not file://$docdir/README.md"
[ "${docdir#*/share/doc/}" = tubetree ] || fail "DOCDIR $docdir is not .../share/doc/tubetree"
grep -q '<license>BSD-3-Clause' <<<"$xml" || fail "the Slicer description's license is not BSD-3-Clause"
grep -q 'BSD 3-Clause License' "$doc/docs/LICENSE.md" || fail "docs/LICENSE.md has no license text"
grep -qx 'License: BSD-3-Clause' "$lib/pkgconfig/tubetree.pc" || fail "tubetree.pc names no license"
grep -q 'BSD-3-Clause' "$src/README.md" || fail "the README names no license"

echo "install_prefix: $prefix complete; libtubetree.so.0 exports $n functions"
