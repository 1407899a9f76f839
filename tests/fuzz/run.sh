#!/usr/bin/env bash
# Builds the LOC/FIN decoder fuzz target with clang's libFuzzer (+ AddressSanitizer and UBSan) and
# runs it for a short time. Usage: tests/fuzz/run.sh [SECONDS]   (default 20)
set -euo pipefail
cd "$(dirname "$0")/../.."
SECONDS_TO_RUN=${1:-20}
if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found; skipping (the corpus replay test still runs under ctest)"
  exit 0
fi
OUT=build/fuzz
mkdir -p "$OUT/corpus"
cp tests/fuzz/corpus/* "$OUT/corpus/"
clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I. -I/usr/include/eigen3 \
  tests/fuzz/stream_decoder_fuzz.cc sync/stream_decoder.cc sync/loc_packet.cc core/pose.cc \
  -o "$OUT/stream_decoder_fuzz"
"$OUT/stream_decoder_fuzz" -max_total_time="$SECONDS_TO_RUN" -max_len=4096 "$OUT/corpus" 2>&1 | tail -3
echo "fuzz: stream decoder ran ${SECONDS_TO_RUN} s without a crash"
