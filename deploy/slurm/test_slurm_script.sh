#!/usr/bin/env bash
# CTest slurm_script_dry_run: robohop-slurm.sh without a cluster (--dry-run):
# the sbatch scripts it writes (the array, the shard command with the map
# options passed through, GPU and CPU requests, the merge after afterok with
# --kill-on-invalid-dep) and its refusals (exit 2 naming the option).
#
#   test_slurm_script.sh ROBOHOP_BINARY
set -uo pipefail
robohop=${1:?usage: test_slurm_script.sh ROBOHOP_BINARY}
here=$(cd "$(dirname "$0")" && pwd)
submit=$here/robohop-slurm.sh
t=$(mktemp -d /tmp/robohop_slurm_script.XXXXXX)
trap 'rm -rf "$t"' EXIT
fail() {
  echo "FAIL: $*"
  exit 1
}
printf '/images/a b.jpg\n/images/c.jpg\n' > "$t/list.txt"

out=$("$submit" --image-list "$t/list.txt" --shards 7 --work "$t/w" -o "$t/map.db" --robohop "$robohop" \
  --gpus 1 --cpus-per-task 4 --mem 8G --time 1:00:00 --partition gpu --max-parallel 2 \
  --sbatch-arg=--account=lab --dry-run -- --keypoints sift --segmenter-model-dir "/models/my sam") ||
  fail "dry run failed: $out"
map=$t/w/map.sbatch
merge=$t/w/merge.sbatch
expect() { grep -qF -- "$2" "$1" || { cat "$1"; fail "$(basename "$1") lacks: $2"; }; }
expect "$map" "#SBATCH --array=0-6%2"
expect "$map" "#SBATCH --gres=gpu:1"
expect "$map" "#SBATCH --cpus-per-task=4"
expect "$map" "#SBATCH --mem=8G"
expect "$map" "#SBATCH --time=1:00:00"
expect "$map" "#SBATCH --partition=gpu"
expect "$map" "#SBATCH --output=$(cd "$t/w" && pwd -P)/logs/map-%A_%a.log"
expect "$map" "--shard auto/7 --keypoints sift --segmenter-model-dir /models/my\\ sam --threads 4"
expect "$map" "shard \$shard of 7 FAILED"
expect "$merge" "merge --shards $(cd "$t/w" && pwd -P)/shards -o $t/map.db --json"
grep -q -- "--gres" "$merge" && fail "the merge job asks for a GPU"
echo "$out" | grep -qF -- "--dependency=afterok:ARRAY_ID --kill-on-invalid-dep=yes --account=lab" ||
  fail "the merge's sbatch line: $out"
bash -n "$map" || fail "map.sbatch is not valid bash"
bash -n "$merge" || fail "merge.sbatch is not valid bash"

# --threads given in the map options is kept, not doubled.
"$submit" --image-list "$t/list.txt" --shards 2 --work "$t/w2" -o "$t/map.db" --robohop "$robohop" --dry-run \
  -- --threads 3 >/dev/null || fail "dry run with --threads"
[ "$(grep -o -- '--threads' "$t/w2/map.sbatch" | wc -l)" = 1 ] || fail "--threads doubled: $(cat "$t/w2/map.sbatch")"

# Refusals: exit 2, the option named.
refuse() {
  local want=$1
  shift
  local msg rc
  msg=$("$submit" "$@" 2>&1)
  rc=$?
  [ "$rc" = 2 ] || fail "exit $rc (expected 2) for: $*"
  echo "$msg" | grep -qF -- "$want" || fail "message '$msg' does not name $want"
}
common=(--image-list "$t/list.txt" --work "$t/w3" -o "$t/map.db" --robohop "$robohop" --dry-run)
refuse "--shards" "${common[@]}"
refuse "--shards must be" "${common[@]}" --shards 0
refuse "--shards must be" "${common[@]}" --shards x
refuse "--image-list: cannot read" --image-list "$t/none.txt" --shards 2 --work "$t/w3" -o "$t/map.db" \
  --robohop "$robohop" --dry-run
refuse "'--shard' is set by this script" "${common[@]}" --shards 2 -- --shard 0/2
refuse "unknown option '--bogus'" "${common[@]}" --shards 2 --bogus
refuse "--gpus must be" "${common[@]}" --shards 2 --gpus -1
refuse "-o: the folder" --image-list "$t/list.txt" --shards 2 --work "$t/w3" -o "$t/no/map.db" \
  --robohop "$robohop" --dry-run
echo PASS
