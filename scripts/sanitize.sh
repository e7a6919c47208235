#!/usr/bin/env bash
# ASan + UBSan build with clang 14, its tests, and a short libFuzzer run of
# every fuzz target (fuzz/). Called by scripts/test.sh when clang 14 and
# libFuzzer are installed.
#
#   bash scripts/sanitize.sh                   # core modules' tests + 20 s per fuzzer
#   bash scripts/sanitize.sh --all             # every test, through CTest
#   bash scripts/sanitize.sh --fuzz-seconds 600 --no-tests   # a longer fuzz run
#
# New inputs a run finds go to build-sanitize/fuzz/found/<target>/ (merge
# them into fuzz/corpus/ with -merge=1, see fuzz/README.md); a crash leaves
# its input in build-sanitize/fuzz/artifacts/ and fails the script.
set -euo pipefail
cd "$(dirname "$0")/.."

# The modules whose tests run by default: the parsers, loaders and
# algorithms the fuzzers and the map file depend on (about 110 translation
# units; --all builds the other 140 too).
CORE_MODULES=(core segmentation description keypoints text graph storage planning pano llm queries)
ALL=0 TESTS=1 FUZZ_SECONDS=20
while [ $# -gt 0 ]; do
  case "$1" in
    --all) ALL=1 ;;
    --no-tests) TESTS=0 ;;
    --fuzz-seconds) FUZZ_SECONDS="$2"; shift ;;
    --fuzz-seconds=*) FUZZ_SECONDS="${1#*=}" ;;
    -h|--help) sed -n 2,13p "$0"; exit 0 ;;
    *) echo "sanitize.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
case "$FUZZ_SECONDS" in ''|*[!0-9]*) echo "sanitize.sh: --fuzz-seconds needs a whole number, got '$FUZZ_SECONDS'" >&2; exit 2 ;; esac

CXX_BIN="${ROBOHOP_SANITIZE_CXX:-clang++-14}"
if ! command -v "$CXX_BIN" >/dev/null 2>&1; then
  echo "sanitize.sh: $CXX_BIN not found (apt-get install clang-14 libfuzzer-14-dev)" >&2
  exit 1
fi
BUILD_DIR="${ROBOHOP_SANITIZE_BUILD_DIR:-build-sanitize}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
# With -g, ccache also hashes the working directory (it lands in the debug
# info), so every clone of the checkout would recompile the sanitizer build;
# the reports name files relative to it anyway.
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
# -O1 -g1: fast enough tests, line numbers in reports, assertions on. No
# libtorch, Python or ROS: their libraries are not instrumented.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Sanitize \
  -DCMAKE_CXX_COMPILER="$CXX_BIN" -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1" \
  -DROBOHOP_SANITIZE=ON -DROBOHOP_BUILD_FUZZERS=ON -DROBOHOP_WITH_TORCH=OFF \
  -DROBOHOP_BUILD_PYTHON=OFF -DROBOHOP_WITH_ROS=OFF -DROBOHOP_BUILD_BENCH=OFF >/dev/null

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# OpenCV's gphoto2 video backend probes USB cameras when a video is opened
# and leaks libgphoto2's and libusb's device lists (not robohop's memory, and
# unreported by LSan's fast unwinder through those libraries' frames).
export OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0"

start=$(date +%s)
if [ "$TESTS" = 1 ]; then
  if [ "$ALL" = 1 ]; then
    cmake --build "$BUILD_DIR" -j "$(nproc)"
    (cd "$BUILD_DIR" && ctest --output-on-failure -j "$(nproc)" --timeout 3600)
  else
    targets=()
    for m in "${CORE_MODULES[@]}"; do targets+=("robohop_${m}_test"); done
    cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${targets[@]}" fuzzers
    for m in "${CORE_MODULES[@]}"; do
      echo "== sanitized tests: $m" >&2
      # The tests' working directory, as CTest runs them.
      (cd "$BUILD_DIR" && "./src/robohop/$m/robohop_${m}_test" --gtest_brief=1)
    done
  fi
fi
cmake --build "$BUILD_DIR" -j "$(nproc)" --target fuzzers
echo "sanitize.sh: build and tests took $(( $(date +%s) - start )) s" >&2

[ "$FUZZ_SECONDS" -gt 0 ] || exit 0
FUZZ_DIR="$BUILD_DIR/fuzz"
mkdir -p "$FUZZ_DIR/artifacts"
export ROBOHOP_FUZZ_TMP="$(mktemp -d)"
trap 'rm -rf "$ROBOHOP_FUZZ_TMP"' EXIT
run_one() {
  local name="$1" found="$FUZZ_DIR/found/$1"
  mkdir -p "$found"
  # found/ first: new inputs are written there, the committed seeds are only read.
  "$FUZZ_DIR/$name" -max_total_time="$FUZZ_SECONDS" -timeout=20 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$FUZZ_DIR/artifacts/$name-" \
    "$found" "fuzz/corpus/$name" >"$FUZZ_DIR/$name.log" 2>&1
}
names=(rle_fuzz npy_fuzz coco_rle_fuzz pano_json_fuzz clip_tokenizer_fuzz llm_reply_fuzz map_file_fuzz)
failed=()
pids=()
jobs_max="$(nproc)"
for name in "${names[@]}"; do
  run_one "$name" & pids+=("$!:$name")
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do sleep 1; done
done
for entry in "${pids[@]}"; do
  wait "${entry%%:*}" || failed+=("${entry#*:}")
done
printf '%-22s %10s %8s %8s\n' target executions exec/s corpus >&2
for name in "${names[@]}"; do
  log="$FUZZ_DIR/$name.log"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  corpus=$(find "$FUZZ_DIR/found/$name" "fuzz/corpus/$name" -type f 2>/dev/null | wc -l)
  printf '%-22s %10s %8s %8s\n' "$name" "${execs:-?}" "${rate:-?}" "$corpus" >&2
done
if [ "${#failed[@]}" -gt 0 ]; then
  for name in "${failed[@]}"; do
    echo "== $name failed; the end of its log ($FUZZ_DIR/$name.log):" >&2
    tail -40 "$FUZZ_DIR/$name.log" >&2
  done
  echo "sanitize.sh: fuzzers failed: ${failed[*]} (inputs in $FUZZ_DIR/artifacts/)" >&2
  exit 1
fi
echo "sanitize.sh: ${#names[@]} fuzzers ran ${FUZZ_SECONDS} s each, no crash, leak or UB" >&2
