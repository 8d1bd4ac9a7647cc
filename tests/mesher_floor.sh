#!/usr/bin/env bash
# tests/mesher_floor.sh LIB: LIB (every object of tt_mesher, linked with
# --no-undefined) depends on libc and libm only, and every symbol it takes
# from outside is versioned by glibc.
set -uo pipefail
lib=$1
deps=$(ldd "$lib" | awk '{print $1}' | grep -v -E '^(linux-vdso\.so\.1|libc\.so\.6|libm\.so\.6|/lib64/ld-linux-x86-64\.so\.2|/lib/ld-linux[-a-z0-9_.]*)$')
if [ -n "$deps" ]; then
  echo "the mesher floor links more than libc and libm:"; echo "$deps"; exit 1
fi
foreign=$(nm -D --undefined-only "$lib" | awk '{print $NF}' | grep -v -E '@GLIBC_[0-9.]+$' \
          | grep -v -E '^(__gmon_start__|_ITM_(de)?registerTMCloneTable|__cxa_finalize)$')
if [ -n "$foreign" ]; then
  echo "the mesher floor takes symbols from outside glibc:"; echo "$foreign"; exit 1
fi
echo "mesher floor: $(ldd "$lib" | awk '{print $1}' | tr '\n' ' ')"
echo "undefined symbols, all from glibc: $(nm -D --undefined-only "$lib" | wc -l)"
