#!/usr/bin/env bash
# The sanitizer run of CI (scripts/test.sh calls it): povscan built with AddressSanitizer and
# UndefinedBehaviorSanitizer (scripts/build_sanitized.sh), its unit tests run there, then every
# fuzz target briefly (tests/fuzz/run.sh).
# Usage: scripts/sanitizers.sh [BUILD_DIR] [FUZZ_SECONDS_PER_TARGET]   (default build-asan, 8)
#
# Left out, and why (docs/reliability.md): the benchmarks (speed, not correctness), and the tests
# labelled `renders`, whose time is spent in povray (a separate process ASan cannot see into; the
# povscan code around it is run by the other tests and the fuzz targets).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build-asan}
FUZZ_SECONDS=${2:-8}
scripts/build_sanitized.sh "$BUILD"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
[ -x /usr/lib/llvm-14/bin/llvm-symbolizer ] && export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
# Instrumented at -O1 the stage-2 planning test has taken from 10 s to 9 min (docs/reliability.md):
# a longer time-out than the plain run's 600 s, so that CI does not fail on its time alone.
(cd "$BUILD" && ctest -j"$(nproc)" --output-on-failure --timeout 1800 -LE renders)
tests/fuzz/run.sh "$BUILD" "$FUZZ_SECONDS"
