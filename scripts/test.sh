#!/usr/bin/env bash
# Installs what is missing, builds, runs every test (ctest; tests that render use the real povray
# binary on small images), then the sanitizer run: the unit tests under AddressSanitizer and
# UndefinedBehaviorSanitizer and every fuzz target briefly (scripts/sanitizers.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
(cd build && ctest -j"$(nproc)" --output-on-failure --timeout 600)
scripts/sanitizers.sh build-asan 8
