#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest; tests that render use the real
# povray binary on small images).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
cd build
ctest -j"$(nproc)" --output-on-failure --timeout 600
