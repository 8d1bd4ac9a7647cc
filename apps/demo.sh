#!/usr/bin/env bash
# The README's main command: installs what it needs, builds tubetree (release)
# and runs the main job on the embedded default — the phantom CT study
# through the whole pipeline — then prints where the outputs are.
# Builds only the program (the tests have their own command, tests/run.sh).
# Idempotent: a second run rebuilds only what changed and replaces out/demo.
#   bash apps/demo.sh [OUTDIR]      (default out/demo)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/demo}"
bash apps/install-deps.sh
echo "demo: configuring and building (release) ..." >&2
cmake --preset release >/dev/null
cmake --build --preset release --target tubetree -j"$(nproc 2>/dev/null || echo 2)" >/dev/null
mkdir -p "$(dirname "$out")"
build/bin/tubetree demo -o "$out" --force
