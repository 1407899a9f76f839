#!/usr/bin/env bash
# The long fuzz runs of docs/reliability.md: every target (or those named) for at least RUNS
# executions (default 10 million), niced, each from a copy of its corpus, with ASan and UBSan, in a
# build of their own at -O2 (build-fuzz; the CI sanitizer stage's build-asan is at -O1).
# Logs go to BUILD_DIR/fuzz_long/<target>/log; the execution counts are printed at the end. A
# crash, a sanitizer report, an input slower than 10 s or more than 2 GB stops that target and
# fails the script, leaving the input beside the log. libFuzzer's timeout is wall-clock time: on a
# machine busy with other work a niced run is starved and an input of 0.1 s CPU can pass 10 s
# (seen: a probe input, 0.1 s under ASan, timed out at nice 19 under a load of 9), so either run
# at FUZZ_NICE=0 or raise FUZZ_TIMEOUT (seconds, default 10). FUZZ_NICE (default 19) sets the niceness;
# FUZZ_RSS_MB (default 2048) the process's resident limit, which covers libFuzzer's own corpus and
# feature tables besides the target (one allocation above 2 GB fails whatever it is).
# FUZZ_FORK=N (default 0: one process) runs libFuzzer's fork mode, N worker processes sharing one
# corpus; the count is then the total of all workers ("fuzzed for N iterations"), and a crash in
# any worker stops the run as before.
# Usage: scripts/fuzz_long.sh [BUILD_DIR] [RUNS] [TARGET...]   (default build-fuzz 10000000, all)
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build-fuzz}
RUNS=${2:-10000000}
shift $(($# < 2 ? $# : 2))
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(stream_decoder stl ply probe scene profiles)
[ -x "$BUILD/tests/scene_fuzz" ] || OPT=-O2 scripts/build_sanitized.sh "$BUILD" || exit 1
# ASan's own memory would grow with the run: each new allocation stack goes into its stack depot
# for good (the probe target grew 0.6 MB and the scene target 1.7 MB per 1000 executions at the
# default 30 frames, and 10 million would pass any limit), so allocation stacks keep 5 frames and
# the quarantine 64 MB; a finding is replayed with full stacks by BUILD_DIR/tests/<target>_fuzz FILE.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:malloc_context_size=5:quarantine_size_mb=64}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
[ -x /usr/lib/llvm-14/bin/llvm-symbolizer ] && export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
status=0
for target in "${TARGETS[@]}"; do
  work="$BUILD/fuzz_long/$target"
  mkdir -p "$work/corpus"
  cp tests/fuzz/corpus/$target/* "$work/corpus/"
  bin=$(realpath "$BUILD/tests/${target}_fuzz")
  start=$(date +%s)
  fork=()
  [ "${FUZZ_FORK:-0}" -gt 0 ] && fork=(-fork="$FUZZ_FORK")
  (cd "$work" && nice -n "${FUZZ_NICE:-19}" "$bin" -runs="$RUNS" -timeout="${FUZZ_TIMEOUT:-10}" \
      -rss_limit_mb="${FUZZ_RSS_MB:-2048}" -malloc_limit_mb=2048 -max_len=8192 \
      -print_final_stats=1 "${fork[@]}" corpus >log 2>&1)
  rc=$?
  runs=$(sed -n -e 's/^stat::number_of_executed_units: *//p' \
    -e 's/^INFO: fuzzed for \([0-9]*\) iterations.*/\1/p' "$work/log" | tail -1)
  echo "fuzz_long: $target: ${runs:-?} executions in $(($(date +%s) - start)) s, exit $rc" \
    | tee -a "$BUILD/fuzz_long/summary.txt"
  [ $rc -eq 0 ] || { tail -30 "$work/log"; status=1; }
done
exit $status
