#!/usr/bin/env bash
# Installs what is missing, builds Kolsky and runs its main job: `kolsky demo` (docs/demo.md),
# the whole chain on the embedded Specimen III at 100 MPa. Extra arguments go to the demo
# (for example --quick, or --out DIR; the default output folder is ./kolsky-demo).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# A compiler cache when available: a rebuild of unchanged sources (another clone of the
# repository, CI on a machine that built before) reuses the objects. Paths are hashed relative
# to the repository root, so clones in other folders share the cache.
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
cmake --build build -j "$(nproc)" --target kolsky
build/bin/kolsky demo "$@"
