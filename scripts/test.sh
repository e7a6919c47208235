#!/usr/bin/env bash
# Builds robohop and runs the whole test suite through CTest. Tests that need
# ../shared (real data) skip with a message when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd "${ROBOHOP_BUILD_DIR:-build}"
ctest --output-on-failure -j "$(nproc)" --timeout 1200
