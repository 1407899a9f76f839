#!/usr/bin/env bash
# Installs what is missing, builds, fuzzes the LOC/FIN decoder briefly, and runs every test
# (ctest; tests that render use the real povray binary on small images).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
tests/fuzz/run.sh 20
cd build
ctest -j"$(nproc)" --output-on-failure --timeout 600
