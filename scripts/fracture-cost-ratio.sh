#!/bin/bash
# Issue 5's bar, measured on a host whose speed drifts between minutes: runs issue 4's elastic
# benchmark (BM_SpecimenIII, springs mode) and the fracture scene (BM_SpecimenIIIFractureSharedFaces)
# one after the other on one thread, ROUNDS times, and prints each pair's cost per block-step and
# their ratio (the bar: at most 1.5).
# Usage: scripts/fracture-cost-ratio.sh [BENCHMARK_BINARY] [ROUNDS]
# On this VM pin it to one vCPU (taskset -c 1 scripts/fracture-cost-ratio.sh ...): vCPU 0 runs
# the same binary up to 20 % slower and unpinned rounds drift (docs/performance.md, session 10).
set -euo pipefail
bin=${1:-build/benchmarks/kolsky_solver_benchmark}
rounds=${2:-3}
[[ -x "$bin" ]] || { echo "fracture-cost-ratio: no benchmark binary at '$bin'" >&2; exit 1; }
rate() {  # block-steps per second (M/s) of one benchmark
  "$bin" --benchmark_filter="$1" 2>&1 | sed -n 's/.*block_steps_per_s=\([0-9.]*\)M\/s.*/\1/p'
}
for ((i = 1; i <= rounds; ++i)); do
  elastic=$(rate 'BM_SpecimenIII/1')
  fracture=$(rate 'BM_SpecimenIIIFractureSharedFaces/1')
  awk -v e="$elastic" -v f="$fracture" 'BEGIN {
    printf "elastic %.1f ns  fracture %.1f ns  ratio %.3f\n", 1e3 / e, 1e3 / f, e / f }'
done
