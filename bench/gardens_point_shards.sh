#!/bin/sh
# Issue 27's acceptance on Gardens Point day_left (200 frames): the map of
# one `robohop map` run against 4 shards (`map --shard K/4`, run one after
# the other here; a Slurm array runs them at once) joined by `merge
# --shards`. Prints the wall times and whether the two maps are equal:
# `export --format edgelist` byte for byte, and the descriptors (sqlite3's
# hex of every descriptor row, in node order) bit for bit.
#
#   sh bench/gardens_point_shards.sh [BUILD_DIR] [OUT_DIR] [MAP FLAGS ...]
#
# Not a test: it prints and asserts nothing. Needs ../shared/data and the
# sqlite3 shell.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
out=${2:-/tmp/robohop_gardens_point_shards}
[ $# -ge 2 ] && shift 2 || shift $#
robohop=$build/bin/robohop
data=$here/../../shared/data/gardens_point/day_left
rm -rf "$out"
mkdir -p "$out"
now() { date +%s.%N; }
t0=$(now)
"$robohop" map "$data" -o "$out/one.db" "$@" >/dev/null
t1=$(now)
for k in 0 1 2 3; do
  "$robohop" map "$data" -o "$out/shards" --shard $k/4 "$@" >/dev/null
  eval "s$k=$(now)"
done
t2=$(now)
"$robohop" merge --shards "$out/shards" -o "$out/joined.db" >/dev/null
t3=$(now)
"$robohop" export "$out/one.db" --format edgelist -o "$out/one.edges.txt" >/dev/null
"$robohop" export "$out/joined.db" --format edgelist -o "$out/joined.edges.txt" >/dev/null
edges=$(cmp -s "$out/one.edges.txt" "$out/joined.edges.txt" && echo identical || echo DIFFERENT)
q="SELECT hex(data) FROM descriptors ORDER BY node_id"
sqlite3 "$out/one.db" "$q" >"$out/one.desc.txt"
sqlite3 "$out/joined.db" "$q" >"$out/joined.desc.txt"
desc=$(cmp -s "$out/one.desc.txt" "$out/joined.desc.txt" && echo identical || echo DIFFERENT)
echo "one run          $(echo "$t1 - $t0" | bc) s"
echo "shard 0..3       $(echo "$s0 - $t1" | bc) $(echo "$s1 - $s0" | bc) $(echo "$s2 - $s1" | bc) $(echo "$s3 - $s2" | bc) s (longest: the array's time)"
echo "merge --shards   $(echo "$t3 - $t2" | bc) s"
echo "edge list        $edges ($(wc -l <"$out/one.edges.txt") lines, md5 $(md5sum <"$out/one.edges.txt" | cut -c1-12) vs $(md5sum <"$out/joined.edges.txt" | cut -c1-12))"
echo "descriptors      $desc ($(wc -l <"$out/one.desc.txt") rows)"
