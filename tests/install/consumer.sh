#!/usr/bin/env bash
# ctest install_find_package / install_pkg_config: a separate C project built
# against the installed prefix only, and run.
#   consumer.sh cmake|vtk|pkg-config SOURCE_DIR PREFIX WORK_DIR
# (vtk: the VTK filter as tubetree::vtkfilter, find_package COMPONENTS vtkfilter)
set -euo pipefail
mode=$1 src=$2 prefix=$3 work=$4
rm -rf "$work"; mkdir -p "$work"
case $mode in
  cmake)
    # Only the prefix: no path into this build tree.
    cmake -S "$src" -B "$work" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$work" >/dev/null
    # The installed library, not the build tree's: CMake's build RPATH points at the prefix.
    deps=$(ldd "$work/consumer")
    grep -q "=> $prefix/lib/libtubetree.so.0 " <<<"$deps" \
      || { echo "consumer does not load $prefix/lib/libtubetree.so.0: $deps" >&2; exit 1; }
    "$work/consumer" ;;
  vtk)
    cmake -S "$src" -B "$work" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$work" >/dev/null
    deps=$(ldd "$work/consumer_vtk")
    for l in libtt_vtkfilter.so.0 libtubetree.so.0; do
      grep -q "=> $prefix/lib/$l " <<<"$deps" \
        || { echo "consumer_vtk does not load $prefix/lib/$l: $deps" >&2; exit 1; }
    done
    "$work/consumer_vtk" ;;
  pkg-config)
    export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
    flags=$(pkg-config --cflags --libs tubetree)
    echo "pkg-config --cflags --libs tubetree: $flags"
    [ "$(pkg-config --modversion tubetree)" = "$(sed -n "s/^VERSION = '\(.*\)'/\1/p" \
        "$prefix/lib/python3/dist-packages/tubetree/_build.py")" ] || { echo "version mismatch" >&2; exit 1; }
    # shellcheck disable=SC2086
    cc -std=c11 -o "$work/consumer" "$src/consumer.c" $flags
    LD_LIBRARY_PATH=$prefix/lib "$work/consumer" ;;
  *) echo "consumer.sh: unknown mode $mode" >&2; exit 2 ;;
esac
