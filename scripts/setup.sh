#!/usr/bin/env bash
# Installs the Debian 12 packages povscan needs (only those missing), then configures and builds.
# Usage: scripts/setup.sh [build-dir]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build}

PACKAGES=(
  build-essential cmake pkg-config
  povray                                  # the renderer, run as a separate process
  libeigen3-dev libyaml-cpp-dev libcli11-dev libembree-dev libopenimageio-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev
  libopencv-features2d-dev                # the circle-grid target's blob detector (calib/)
  libfcl-dev                              # collision and clearance checks (robot/)
  nlohmann-json3-dev                      # session.json, the reports, calibration.json (a real JSON lib)
  linuxcnc-uspace                         # LinuxCNC's standalone rs274 interpreter: every G-code
                                          # program povscan writes is checked by it (machining/)
  libgtest-dev libgmock-dev libbenchmark-dev
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
