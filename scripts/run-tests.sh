#!/usr/bin/env bash
# Installs what is missing, builds Kolsky and runs the whole test suite.
#   scripts/run-tests.sh             Release build in build/
#   scripts/run-tests.sh --sanitize  AddressSanitizer + UBSan build in build-sanitize/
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
build=build
flags=(-DCMAKE_BUILD_TYPE=Release)
if [[ "${1:-}" == "--sanitize" ]]; then
  build=build-sanitize
  # -O1 with line tables only: ASan's recommended optimisation level, and about 40 % less
  # compile time than -O2 -g (the sanitizer build dominated CI's wall time). No NDEBUG: this is
  # the build in which the libraries' assert()s are compiled and run.
  flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1"
    -DKOLSKY_SANITIZE=ON -DKOLSKY_BUILD_BENCHMARKS=OFF)
  export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
fi
cmake -S . -B "$build" -G Ninja "${flags[@]}" "${launcher[@]}" >/dev/null
cmake --build "$build" -j "$(nproc)"
# The sanitizer build skips the three-shot calibration twins (calibrate.MultiShotTwins.*: three
# to four minutes each in Release, several times that under ASan); the Release build runs them.
exclude=()
if [[ "$build" == build-sanitize ]]; then exclude=(-E 'MultiShotTwins'); fi
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600 "${exclude[@]}"
