#!/usr/bin/env bash
# Builds robohop and runs the whole test suite through CTest. Tests that need
# ../shared (real data) skip with a message when it is absent. Then, when
# clang 14 and libFuzzer are installed, the sanitizer build: the core
# modules' tests under ASan + UBSan and a short run of every fuzz target
# (scripts/sanitize.sh; ROBOHOP_FUZZ_SECONDS per target, default 20;
# ROBOHOP_SANITIZE=0 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
(
  cd "${ROBOHOP_BUILD_DIR:-build}"
  ctest --output-on-failure -j "$(nproc)" --timeout 1200
)
if [ "${ROBOHOP_SANITIZE:-1}" = 0 ]; then
  echo "test.sh: sanitizer build and fuzzing skipped (ROBOHOP_SANITIZE=0)" >&2
elif ! command -v clang++-14 >/dev/null 2>&1 ||
     ! compgen -G "/usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a" >/dev/null; then
  echo "test.sh: sanitizer build and fuzzing skipped: clang-14 or libfuzzer-14-dev is not installed (scripts/install_deps.sh installs them)" >&2
else
  bash scripts/sanitize.sh --fuzz-seconds "${ROBOHOP_FUZZ_SECONDS:-20}"
fi
