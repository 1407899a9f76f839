#!/usr/bin/env bash
# Peak resident memory of a long scan: the stream should hold no image set and no cloud, so the
# peak stays far below what 10 000 frames of images or points would take.
# Usage: bench/memory_bench.sh [FRAMES] [BUILD_DIR]    (default 10000 frames, build/)
# Renders FRAMES x 2 images of the paper probe (about 15 images/s on 2 cores), into a temporary
# folder that is removed afterwards.
set -euo pipefail
cd "$(dirname "$0")/.."
FRAMES=${1:-10000}
BUILD=${2:-build}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
/usr/bin/time -f "%M %e" -o "$OUT/time" "$BUILD/apps/povscan" scan bench/data/long_step_block.yaml \
  -o "$OUT/scan" --max-frames "$FRAMES" -q > "$OUT/log"
read -r rss_kb wall_s < "$OUT/time"
points=$(sed -n 's/^ *"points": \([0-9]*\),$/\1/p' "$OUT/scan/report.json" | head -1)
echo "memory_bench: $FRAMES frames, $points points, peak RSS $((rss_kb / 1024)) MB, wall $wall_s s"
