#!/bin/sh
# Issue 26's acceptance for links across sessions on Gardens Point: maps
# day_left and day_right (classical, and again with --keypoints sift), merges
# each pair in memory and scores the cross-session edges
# (bench/link_sessions.cc: precision with a 5-frame radius, fraction of
# day_right's frames linked; all frames, frames 0-99 (the defaults of
# sessions/links.h were tuned on them) and frames 100-199 (reported)).
#
#   sh bench/gardens_point_links.sh [BUILD_DIR] [OUT_DIR] [--set FIELD=VALUE ...]
#
# Not a test: it prints JSON and asserts nothing. Maps are reused when
# OUT_DIR already holds them.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
out=${2:-/tmp/robohop_gardens_point_links}
[ $# -ge 2 ] && shift 2 || shift $#
data=$here/../../shared/data/gardens_point
mkdir -p "$out"
for side in day_left day_right; do
  [ -f "$out/$side.db" ] || "$build/bin/robohop" map "$data/$side" -o "$out/$side.db" >/dev/null
  [ -f "$out/${side}_kp.db" ] || "$build/bin/robohop" map "$data/$side" --keypoints sift -o "$out/${side}_kp.db" >/dev/null
done
echo "# classical"
"$build/bench/robohop_link_sessions" "$out/day_left.db" "$out/day_right.db" --split 100 "$@"
echo "# keypoints sift"
"$build/bench/robohop_link_sessions" "$out/day_left_kp.db" "$out/day_right_kp.db" --split 100 "$@"
