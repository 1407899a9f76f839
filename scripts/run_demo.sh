#!/usr/bin/env bash
# The main job: install what is missing, build, and scan the default example (the paper's Fig. 3
# step block). Writes out/step_block/cloud.ply and out/step_block/report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
build/apps/povscan scan examples/step_block.yaml -o out/step_block "$@"
