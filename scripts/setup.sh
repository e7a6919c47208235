#!/usr/bin/env bash
# Installs the dependencies, builds robohop and runs the built-in demo
# (renders a synthetic sequence, maps it, plans across it, draws the plan).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/bin/robohop demo -o robohop_demo
