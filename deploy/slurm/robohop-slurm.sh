#!/usr/bin/env bash
# A sharded robohop map build on Slurm: a job array of N tasks, task K
# running `robohop map --image-list LIST -o WORK/shards --shard auto/N`
# (K from SLURM_ARRAY_TASK_ID), and a merge job, `robohop merge --shards
# WORK/shards -o MAP`, that Slurm starts only when every task succeeded
# (--dependency=afterok:ARRAY) and cancels when one failed
# (--kill-on-invalid-dep=yes). The mapping itself is robohop's: this script
# only writes the two sbatch scripts and submits them (deploy/README.md).
#
#   robohop-slurm.sh --image-list LIST --shards N --work DIR -o MAP.db
#                    [slurm options] [-- robohop map options...]
#
# Run it again after a failure: finished shards are not redone (robohop map
# --shard is idempotent), the failed ones are, and a new merge job waits for
# them.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: robohop-slurm.sh --image-list LIST --shards N --work DIR -o MAP.db [OPTIONS] [-- MAP_OPTIONS...]

Submits a Slurm job array of N `robohop map --shard auto/N` tasks and a merge
job that runs only when every task succeeded (afterok; cancelled otherwise).

Required:
  --image-list FILE     images, one path a line (robohop map --image-list)
  --shards N            array tasks (shards), 1 or more
  --work DIR            a folder every node sees: shards/, logs/, the sbatch scripts
  -o, --output MAP.db   the merged map (written by the merge job, atomically)

Slurm (both jobs unless said):
  --robohop PATH        robohop on the compute nodes (default: robohop on PATH here)
  --partition P         partition (sbatch --partition)
  --time T              time limit per task (sbatch --time, e.g. 2:00:00)
  --cpus-per-task C     CPUs per map task, also its --threads (default 1)
  --mem M               memory per map task (sbatch --mem, e.g. 8G)
  --gpus G              GPUs per map task: --gres=gpu:G (neural segmenters and
                        describers; pass --device cuda in the map options)
  --max-parallel P      at most P tasks at once (--array=0-(N-1)%P)
  --merge-cpus C        CPUs of the merge job (default 1)
  --merge-mem M         memory of the merge job (sbatch --mem)
  --merge-time T        time limit of the merge job
  --sbatch-arg ARG      any other sbatch argument for both jobs (repeatable),
                        e.g. --sbatch-arg=--account=lab --sbatch-arg=--qos=long
  --dry-run             write the scripts and print the sbatch commands; submit nothing
  -h, --help            this help

After --: options for every `robohop map` task (e.g. --keypoints sift,
--segmenter sam --device cuda). The image list, -o and --shard are set here.

Prints the array and merge job ids, and writes them to WORK/jobs.env.
A failed task's log (WORK/logs/map-ARRAY_K.log) ends with
"robohop-slurm: shard K of N FAILED"; the line also goes to WORK/logs/failed.
EOF
}

die() {
  echo "robohop-slurm.sh: $*" >&2
  exit 2
}

image_list="" shards="" work="" output="" robohop="" partition="" time_limit="" cpus=1 mem="" gpus=""
max_parallel="" merge_cpus=1 merge_mem="" merge_time="" dry_run=0
sbatch_args=() map_args=()
need() { [ $# -ge 2 ] || die "$1 needs a value"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --image-list) need "$@"; image_list=$2; shift 2 ;;
    --shards) need "$@"; shards=$2; shift 2 ;;
    --work) need "$@"; work=$2; shift 2 ;;
    -o | --output) need "$@"; output=$2; shift 2 ;;
    --robohop) need "$@"; robohop=$2; shift 2 ;;
    --partition) need "$@"; partition=$2; shift 2 ;;
    --time) need "$@"; time_limit=$2; shift 2 ;;
    --cpus-per-task) need "$@"; cpus=$2; shift 2 ;;
    --mem) need "$@"; mem=$2; shift 2 ;;
    --gpus) need "$@"; gpus=$2; shift 2 ;;
    --max-parallel) need "$@"; max_parallel=$2; shift 2 ;;
    --merge-cpus) need "$@"; merge_cpus=$2; shift 2 ;;
    --merge-mem) need "$@"; merge_mem=$2; shift 2 ;;
    --merge-time) need "$@"; merge_time=$2; shift 2 ;;
    --sbatch-arg) need "$@"; sbatch_args+=("$2"); shift 2 ;;
    --sbatch-arg=*) sbatch_args+=("${1#--sbatch-arg=}"); shift ;;
    --dry-run) dry_run=1; shift ;;
    -h | --help) usage; exit 0 ;;
    --) shift; map_args=("$@"); break ;;
    *) die "unknown option '$1' (robohop map options go after --; see --help)" ;;
  esac
done

[ -n "$image_list" ] || die "--image-list is required"
[ -n "$shards" ] || die "--shards is required"
[ -n "$work" ] || die "--work is required"
[ -n "$output" ] || die "-o/--output is required"
is_count() { [[ "$1" =~ ^[1-9][0-9]*$ ]] && [ "${#1}" -le 6 ]; }
is_count "$shards" || die "--shards must be a whole number from 1 to 999999, got '$shards'"
is_count "$cpus" || die "--cpus-per-task must be a whole number of 1 or more, got '$cpus'"
is_count "$merge_cpus" || die "--merge-cpus must be a whole number of 1 or more, got '$merge_cpus'"
[ -z "$gpus" ] || is_count "$gpus" || die "--gpus must be a whole number of 1 or more, got '$gpus'"
[ -z "$max_parallel" ] || is_count "$max_parallel" ||
  die "--max-parallel must be a whole number of 1 or more, got '$max_parallel'"
for a in "${map_args[@]+"${map_args[@]}"}"; do
  case "$a" in
    --shard | --shard=* | --image-list | --image-list=* | -o | --output | --output=*)
      die "robohop map option '$a' is set by this script; leave it out" ;;
  esac
done
[ -f "$image_list" ] && [ -r "$image_list" ] || die "--image-list: cannot read '$image_list'"
if [ -z "$robohop" ]; then
  robohop=$(command -v robohop) || die "no robohop on PATH; give --robohop PATH"
fi
[ -x "$robohop" ] || die "--robohop: '$robohop' is not an executable file"
command -v sbatch >/dev/null 2>&1 || [ "$dry_run" = 1 ] || die "sbatch not found (is Slurm's client installed?)"

abs() { (cd "$(dirname "$1")" && printf '%s/%s' "$(pwd -P)" "$(basename "$1")"); }
mkdir -p "$work/shards" "$work/logs"
work=$(cd "$work" && pwd -P)
image_list=$(abs "$image_list")
robohop=$(abs "$robohop")
[ -d "$(dirname "$output")" ] || die "-o: the folder of '$output' does not exist"
output=$(abs "$output")

# --threads from the task's CPUs unless the map options set it.
threads_given=0
for a in "${map_args[@]+"${map_args[@]}"}"; do
  case "$a" in --threads | --threads=*) threads_given=1 ;; esac
done
[ "$threads_given" = 1 ] || map_args+=(--threads "$cpus")

q() { printf '%q' "$1"; }
quoted_map_args=""
for a in "${map_args[@]}"; do quoted_map_args+=" $(q "$a")"; done
last=$((shards - 1))
array="0-$last${max_parallel:+%$max_parallel}"

{
  echo "#!/bin/bash"
  echo "# Written by deploy/slurm/robohop-slurm.sh: shard \$SLURM_ARRAY_TASK_ID of $shards."
  echo "#SBATCH --job-name=robohop-map"
  echo "#SBATCH --array=$array"
  echo "#SBATCH --output=$work/logs/map-%A_%a.log"
  echo "#SBATCH --cpus-per-task=$cpus"
  [ -z "$partition" ] || echo "#SBATCH --partition=$partition"
  [ -z "$time_limit" ] || echo "#SBATCH --time=$time_limit"
  [ -z "$mem" ] || echo "#SBATCH --mem=$mem"
  [ -z "$gpus" ] || echo "#SBATCH --gres=gpu:$gpus"
  cat <<EOF
set -u
shard=\${SLURM_ARRAY_TASK_ID:?not a Slurm array task}
echo "robohop-slurm: shard \$shard of $shards (job \${SLURM_ARRAY_JOB_ID:-?}_\$shard on \$(hostname))"
$(q "$robohop") map --image-list $(q "$image_list") -o $(q "$work/shards") --shard auto/$shards$quoted_map_args
rc=\$?
if [ \$rc -ne 0 ]; then
  line="robohop-slurm: shard \$shard of $shards FAILED (robohop map exit \$rc; log $work/logs/map-\${SLURM_ARRAY_JOB_ID:-?}_\$shard.log); the merge job is cancelled; fix it and run robohop-slurm.sh again (finished shards are kept)"
  echo "\$line" >&2
  echo "\$line" >> $(q "$work/logs/failed")
fi
exit \$rc
EOF
} > "$work/map.sbatch"

{
  echo "#!/bin/bash"
  echo "# Written by deploy/slurm/robohop-slurm.sh: joins the $shards shards into one map."
  echo "#SBATCH --job-name=robohop-merge"
  echo "#SBATCH --output=$work/logs/merge-%j.log"
  echo "#SBATCH --cpus-per-task=$merge_cpus"
  [ -z "$partition" ] || echo "#SBATCH --partition=$partition"
  [ -z "$merge_time" ] || echo "#SBATCH --time=$merge_time"
  [ -z "$merge_mem" ] || echo "#SBATCH --mem=$merge_mem"
  cat <<EOF
set -u
echo "robohop-slurm: merging $shards shards of $work/shards into $output"
$(q "$robohop") merge --shards $(q "$work/shards") -o $(q "$output") --json
EOF
} > "$work/merge.sbatch"
chmod +x "$work/map.sbatch" "$work/merge.sbatch"

map_cmd=(sbatch --parsable "${sbatch_args[@]+"${sbatch_args[@]}"}" "$work/map.sbatch")
if [ "$dry_run" = 1 ]; then
  printf '%q ' "${map_cmd[@]}"; echo
  printf '%q ' sbatch --parsable --dependency=afterok:ARRAY_ID --kill-on-invalid-dep=yes \
    "${sbatch_args[@]+"${sbatch_args[@]}"}" "$work/merge.sbatch"; echo
  exit 0
fi
array_id=$("${map_cmd[@]}") || die "sbatch of the map array failed"
array_id=${array_id%%;*}  # "id;cluster" on a federation
merge_id=$(sbatch --parsable --dependency=afterok:"$array_id" --kill-on-invalid-dep=yes \
  "${sbatch_args[@]+"${sbatch_args[@]}"}" "$work/merge.sbatch") || {
  echo "robohop-slurm.sh: sbatch of the merge job failed; cancelling array $array_id" >&2
  scancel "$array_id" || true
  exit 1
}
merge_id=${merge_id%%;*}
printf 'ARRAY_JOB_ID=%s\nMERGE_JOB_ID=%s\n' "$array_id" "$merge_id" > "$work/jobs.env"
echo "array job $array_id: $shards map tasks (logs $work/logs/map-${array_id}_K.log)"
echo "merge job $merge_id: after every task succeeded (log $work/logs/merge-$merge_id.log) -> $output"
