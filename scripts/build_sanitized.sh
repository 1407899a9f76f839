#!/usr/bin/env bash
# Configures and builds povscan with clang (C and C++, so that the C plug-ins take the same flags;
# given by absolute path, so that a second run keeps the cache), AddressSanitizer,
# UndefinedBehaviorSanitizer (any UB aborts) and libFuzzer's instrumentation (POVSCAN_FUZZ: the
# tests/fuzz/ targets), at -O1 with line tables (enough for symbolized reports), the benchmarks
# left out. OPT (default -O1: the sanitizer stage of CI, quicker to compile) sets the optimisation;
# scripts/fuzz_long.sh builds its own folder at -O2, which runs the scene target 1.3 x faster.
# Usage: [OPT=-O2] scripts/build_sanitized.sh [BUILD_DIR]   (default build-asan)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build-asan}
if ! command -v clang++ >/dev/null; then
  echo "build_sanitized: clang++ not found (scripts/setup.sh installs it)"
  exit 1
fi
LAUNCHER=()
command -v ccache >/dev/null && LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$BUILD" -DCMAKE_C_COMPILER="$(command -v clang)" -DCMAKE_CXX_COMPILER="$(command -v clang++)" -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_FLAGS="${OPT:--O1} -gline-tables-only" -DPOVSCAN_FUZZ=ON -DPOVSCAN_BUILD_BENCH=OFF "${LAUNCHER[@]}" >/dev/null
cmake --build "$BUILD" -j"$(nproc)"
