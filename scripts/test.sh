#!/usr/bin/env bash
# Installs what is missing (the test tools too: headless Chromium, chromedriver, Selenium), builds,
# runs every test (ctest; tests that render use the real povray binary on small images; the browser
# tests keep their screenshots in build/web_artifacts), then the sanitizer run: the unit tests under
# AddressSanitizer and UndefinedBehaviorSanitizer and every fuzz target briefly
# (scripts/sanitizers.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --with-test-tools build
(cd build && ctest -j"$(nproc)" --output-on-failure --timeout 600)
scripts/sanitizers.sh build-asan 8
