#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz/ for a short time, each from a copy of its corpus
# (tests/fuzz/corpus/<target>/), with AddressSanitizer and UndefinedBehaviorSanitizer.
# Usage: tests/fuzz/run.sh BUILD_DIR [SECONDS_PER_TARGET]   (default 8)
# BUILD_DIR is a POVSCAN_FUZZ build (scripts/sanitizers.sh makes one). A crash, a sanitizer
# report, an input slower than 10 s or a process above 2 GB fails the run; libFuzzer leaves the
# input as BUILD_DIR/fuzz/<target>/crash-* (replay it: BUILD_DIR/tests/<target>_fuzz FILE).
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:?usage: tests/fuzz/run.sh BUILD_DIR [SECONDS]}
SECONDS_PER_TARGET=${2:-8}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
[ -x /usr/lib/llvm-14/bin/llvm-symbolizer ] && export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
for target in stream_decoder stl ply probe scene profiles; do
  bin="$BUILD/tests/${target}_fuzz"
  [ -x "$bin" ] || { echo "fuzz: $bin missing (configure with -DPOVSCAN_FUZZ=ON)"; exit 1; }
  work="$BUILD/fuzz/$target"
  mkdir -p "$work/corpus"
  cp tests/fuzz/corpus/$target/* "$work/corpus/"
  (cd "$work" && "$OLDPWD/$bin" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 \
      -rss_limit_mb=2048 -max_len=8192 corpus >log 2>&1) || {
    tail -40 "$work/log"
    echo "fuzz: $target FAILED (input in $work)"
    exit 1
  }
  echo "fuzz: $target: $(grep -o 'Done [0-9]* runs' "$work/log" | tail -1) in ${SECONDS_PER_TARGET} s, no crash"
done
