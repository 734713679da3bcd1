#!/usr/bin/env bash
# Installs what is missing, builds Kolsky and runs its main job on the shipped study scenarios.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target kolsky
for scenario in data/scenarios/study/specimen-*MPa.toml; do
  build/bin/kolsky scenario check "$scenario"
done
build/bin/kolsky scenario show data/scenarios/study/specimen-III-100MPa.toml
