#!/bin/bash
# Issue 5's bar, measured on a host whose speed drifts between minutes: runs issue 4's elastic
# benchmark (BM_SpecimenIII, springs mode) and the fracture scene (BM_SpecimenIIIFractureSharedFaces)
# one after the other on THREADS threads (default 1), ROUNDS times, and prints each pair's cost per
# block-step and their ratio (the bar: at most 1.5, read on one thread; docs/performance.md "Fifth
# fracture speed pass" gives two threads too).
# Usage: scripts/fracture-cost-ratio.sh [BENCHMARK_BINARY] [ROUNDS] [THREADS]
# On this VM pin it to one vCPU (taskset -c 1 scripts/fracture-cost-ratio.sh ...): vCPU 0 runs
# the same binary up to 20 % slower and unpinned rounds drift (docs/performance.md, session 10).
set -euo pipefail
bin=${1:-build/benchmarks/kolsky_solver_benchmark}
rounds=${2:-3}
threads=${3:-1}
[[ "$threads" == 1 || "$threads" == 2 ]] || { echo "fracture-cost-ratio: THREADS must be 1 or 2 (got '$threads')" >&2; exit 1; }
[[ -x "$bin" ]] || { echo "fracture-cost-ratio: no benchmark binary at '$bin'" >&2; exit 1; }
rate() {  # block-steps per second (M/s) of one benchmark
  "$bin" --benchmark_filter="$1" 2>&1 | sed -n 's/.*block_steps_per_s=\([0-9.]*\)M\/s.*/\1/p'
}
for ((i = 1; i <= rounds; ++i)); do
  elastic=$(rate "BM_SpecimenIII/$threads/")
  fracture=$(rate "BM_SpecimenIIIFractureSharedFaces/$threads/")
  awk -v e="$elastic" -v f="$fracture" 'BEGIN {
    printf "elastic %.1f ns  fracture %.1f ns  ratio %.3f\n", 1e3 / e, 1e3 / f, e / f }'
done
