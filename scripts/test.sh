#!/usr/bin/env bash
# Installs what is missing (the test tools too: headless Chromium, chromedriver, Selenium), builds,
# fuzzes the LOC/FIN decoder briefly, and runs every test (ctest; tests that render use the real
# povray binary on small images; the browser tests keep their screenshots in build/web_artifacts).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --with-test-tools build
tests/fuzz/run.sh 20
cd build
ctest -j"$(nproc)" --output-on-failure --timeout 600
