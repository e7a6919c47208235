#!/usr/bin/env bash
# Installs robohop's build and test dependencies from Debian 12's archive.
# Idempotent: does nothing when every package is already installed.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  libopencv-dev libopencv-contrib-dev libeigen3-dev libsqlite3-dev
  libcli11-dev libfmt-dev libspdlog-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libtbb-dev
  libopenblas0-pthread zlib1g-dev libzip-dev libcpp-httplib-dev libicu-dev
  # the retrieval index's approximate kinds (localization/index.h; optional: exact without it)
  libfaiss-dev liblapack-dev
  libjpeg62-turbo-dev libpng-dev libtiff-dev libwebp-dev
  python3-numpy python3-scipy python3-networkx python3-regex
  python3-dev python3-pybind11 pybind11-dev python3-pytest python3-yaml
  # a single-node Slurm for the sharded-build test (deploy/slurm/test_slurm.sh)
  slurmctld slurmd munge slurm-client
  # `pip install .` offline (pyproject.toml + setup.py) and venvs for it
  python3-pip python3-setuptools python3-wheel python3-venv
  libtorch-dev python3-torch
  # fuzzing (clang 14 + libFuzzer) and the viewer's browser test
  clang-14 libfuzzer-14-dev chromium nodejs
  # ROS 1 (Debian's): roscore, roscpp, rosbag, rostest, messages, cv_bridge
  ros-core-dev catkin ros-message-generation libroscpp-dev librosbag-dev
  librostest-dev python3-rostest python3-roslaunch python3-rosbag
  libstd-msgs-dev libstd-srvs-dev libgeometry-msgs-dev libsensor-msgs-dev
  libnav-msgs-dev libvisualization-msgs-dev libcv-bridge-dev
  libimage-transport-dev libtf2-ros-dev python3-rospy python3-genpy python3-gencpp
  python3-std-msgs python3-std-srvs python3-sensor-msgs python3-geometry-msgs python3-nav-msgs ros-std-msgs
  # Debian's rosbag/bag.h includes pluginlib's (ROS 2) headers: the ROS bag plugin needs them
  pluginlib-dev libclass-loader-dev librcpputils-dev librcutils-dev libament-index-cpp-dev
)
missing=()
# Debian's npm is its own package; a Node.js that bundles npm (NodeSource's)
# conflicts with it.
command -v npm >/dev/null 2>&1 || PACKAGES+=(npm)
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "installing: ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# The viewer's browser test drives Chromium with puppeteer-core from npm, at
# the version pinned in web/test/package-lock.json (`npm ci`: exactly the
# lock file). Reinstalled only when the lock file changed.
WEB_TEST="$(cd "$(dirname "$0")/.." && pwd)/web/test"
if command -v npm >/dev/null 2>&1 && [ -f "$WEB_TEST/package-lock.json" ]; then
  stamp="$WEB_TEST/node_modules/.package-lock.json"
  if [ ! -f "$stamp" ] || [ "$WEB_TEST/package-lock.json" -nt "$stamp" ]; then
    echo "installing the browser test's npm packages (npm ci in web/test)" >&2
    npm ci --prefix "$WEB_TEST" --no-audit --no-fund >&2 ||
      echo "warning: npm ci failed; the viewer's browser test will be skipped" >&2
  fi
fi
