#!/usr/bin/env bash
# Installs the Debian 12 packages povscan needs (only those missing), then configures and builds.
# Usage: scripts/setup.sh [--with-test-tools] [build-dir]      (default: build)
#   --with-test-tools   also the browser the tests drive (scripts/test.sh passes it)
set -euo pipefail
cd "$(dirname "$0")/.."
TEST_TOOLS=0
if [ "${1:-}" = "--with-test-tools" ]; then TEST_TOOLS=1; shift; fi
BUILD_DIR=${1:-build}

PACKAGES=(
  build-essential cmake pkg-config
  povray                                  # the renderer, run as a separate process
  libeigen3-dev libyaml-cpp-dev libcli11-dev libembree-dev libopenimageio-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev
  libopencv-features2d-dev                # the circle-grid target's blob detector (calib/)
  libfcl-dev                              # collision and clearance checks (robot/)
  nlohmann-json3-dev                      # session.json, the reports, calibration.json (a real JSON lib)
  libssl-dev                              # OpenSSL's libcrypto: the datasets' SHA-256 (dataset/checksums.h)
  linuxcnc-uspace                         # LinuxCNC's standalone rs274 interpreter: every G-code
                                          # program povscan writes is checked by it (machining/)
  libcpp-httplib-dev                      # the live view's HTTP server and Server-Sent Events (live/)
  libjs-three                             # three.js r111 + OrbitControls, embedded in the binary (web/)
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev llvm-14        # the sanitizer build and libFuzzer (docs/reliability.md)
  slurm-wlm munge                         # a one-node Slurm for the cluster test
                                          # (scripts/slurm_local.sh, scripts/cluster_test.sh)
  parallel                                # GNU parallel: the light alternative to Slurm (README)
  jq                                      # the cluster test compares report.json without timings
)
# The pages' tests run in a real browser: headless Chromium driven by Selenium (tests/web/); the
# Python example reads a dataset with OpenCV and numpy alone (examples/python/, docs/dataset.md);
# python3-open3d: tests/cloud/open3d_test.py reads cloud.ply with Open3D; cloudcompare, meshlab
# and xvfb (meshlabserver needs an X display): tests/cloud/cloudcompare_meshlab_test.py.
if [ $TEST_TOOLS -eq 1 ]; then
  PACKAGES+=(chromium chromium-driver python3-selenium python3-opencv python3-numpy python3-open3d
    cloudcompare meshlab xvfb xauth)
fi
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
