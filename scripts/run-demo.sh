#!/usr/bin/env bash
# Installs what is missing, builds Kolsky and runs its main job: `kolsky demo` (docs/demo.md),
# the whole chain on the embedded Specimen III at 100 MPa. Extra arguments go to the demo
# (for example --quick, or --out DIR; the default output folder is ./kolsky-demo).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target kolsky
build/bin/kolsky demo "$@"
