#!/usr/bin/env bash
# CTest slurm_sharded_map: a real single-node Slurm (Debian 12's 22.05) that
# this test starts and stops: a private munged (the package's key, its own
# socket), slurmctld -D and slurmd -D with a temporary slurm.conf (one node,
# 2 CPUs, proctrack/linuxproc, task/none, no accounting, free ports, state
# and spool in a temporary folder). Through deploy/slurm/robohop-slurm.sh it
# then runs
#   1. a 4-task array + afterok merge of the images: the merged map must
#      equal `robohop map` in one run (export --format edgelist byte for
#      byte; info --json's counts and build options);
#   2. the same with one image of shard 2 corrupt: that task fails, the
#      merge job is cancelled (DependencyNeverSatisfied), no merged map is
#      written, and the task's log names the shard;
#   3. the image repaired and the same submission again: the finished
#      shards are kept, shard 2 is built, and the merged map is the one-run map.
# Daemons are stopped and the folder removed on every exit (trap).
# Skipped (exit 77) when not root or a Slurm/munge package is missing.
#
#   test_slurm.sh ROBOHOP_BINARY [IMAGE_FOLDER]
#
# IMAGE_FOLDER: e.g. Gardens Point day_left; without it (or when it does not
# exist) a simulator teach run (robohop sim teach) is rendered.
set -uo pipefail

robohop=${1:?usage: test_slurm.sh ROBOHOP_BINARY [IMAGE_FOLDER]}
images=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
submit=$here/robohop-slurm.sh
skip() {
  echo "SKIPPED: $*"
  exit 77
}
[ "$(id -u)" = 0 ] || skip "the single-node Slurm cluster needs root (slurmd launches the jobs)"
for c in slurmctld slurmd munged munge sbatch squeue scontrol sinfo; do
  command -v "$c" >/dev/null 2>&1 ||
    skip "$c not found: install Debian's slurmctld slurmd munge slurm-client (scripts/install_deps.sh)"
done
[ -r /etc/munge/munge.key ] || skip "/etc/munge/munge.key missing (the munge package creates it)"
id munge >/dev/null 2>&1 || skip "no munge user (the munge package creates it)"
robohop=$(cd "$(dirname "$robohop")" && pwd)/$(basename "$robohop")
[ -x "$robohop" ] || { echo "FAIL: $robohop is not executable"; exit 1; }

t=$(mktemp -d /tmp/robohop_slurm_test.XXXXXX)
chmod 755 "$t"
pids=()
fail() {
  echo "FAIL: $*"
  for f in "$t"/log/slurmctld.log "$t"/log/slurmd.log; do
    [ -f "$f" ] && { echo "--- tail $f"; tail -20 "$f"; }
  done
  exit 1
}
cleanup() {
  local p
  for p in "${pids[@]+"${pids[@]}"}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]+"${pids[@]}"}"; do wait "$p" 2>/dev/null; done
  rm -rf "$t"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# munged of our own: the package's key, a socket in $t (the system's, if
# one runs, is left alone).
mkdir -m 0711 "$t/munge"
chown munge:munge "$t/munge"
runuser -u munge -- munged -F -S "$t/munge/socket" --key-file /etc/munge/munge.key \
  --log-file "$t/munge/log" --pid-file "$t/munge/pid" --seed-file "$t/munge/seed" >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$t/munge/socket" ] && break; sleep 0.1; done
[ -S "$t/munge/socket" ] || fail "munged did not start: $(cat "$t/munge/log" 2>/dev/null)"

# Two free TCP ports.
read -r ctld_port d_port < <(/usr/bin/python3 - <<'EOF'
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])
EOF
) || fail "no free ports"

mkdir -p "$t/state" "$t/spool" "$t/log"
: > "$t/plugstack.conf"
export SLURM_CONF=$t/slurm.conf
cat > "$SLURM_CONF" <<EOF
ClusterName=robohoptest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$t/munge/socket
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/log/slurmctld.log
SlurmdLogFile=$t/log/slurmd.log
PlugStackConfig=$t/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
NodeName=robohop0 NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=robohop0 Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -c -f "$SLURM_CONF" >"$t/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N robohop0 -f "$SLURM_CONF" >"$t/log/slurmd.out" 2>&1 &
pids+=($!)
up=0
for _ in $(seq 100); do
  state=$(sinfo -h -n robohop0 -o %T 2>/dev/null) && [ "$state" = idle ] && { up=1; break; }
  sleep 0.2
done
[ "$up" = 1 ] || fail "the node did not come up idle (sinfo: ${state:-no answer})"
echo "slurm up: slurmctld :$ctld_port, slurmd :$d_port"

# The images.
if [ -z "$images" ] || [ ! -d "$images" ]; then
  "$robohop" sim teach --seed 1 -o "$t/teach" >/dev/null || fail "robohop sim teach failed"
  images=$t/teach/images
fi
find "$images" -maxdepth 1 -type f \( -name '*.jpg' -o -name '*.png' \) | sort > "$t/images.txt"
n_images=$(wc -l < "$t/images.txt")
[ "$n_images" -ge 8 ] || fail "fewer than 8 images in $images"
echo "images: $n_images from $images"

# Waits for jobs to leave the queue; prints each one's state and reason.
wait_jobs() {
  local i
  for i in $(seq 600); do
    [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ] && return 0
    sleep 0.2
  done
  fail "jobs $1 still queued after 120 s: $(squeue -j "$1")"
}
job_field() { scontrol show job "$1" | tr ' ' '\n' | sed -n "s/^$2=//p" | head -1; }

# 1. Four shards and the merge == one run.
mkdir -p "$t/ok"
"$submit" --image-list "$t/images.txt" --shards 4 --work "$t/ok" -o "$t/ok/map.db" --robohop "$robohop" ||
  fail "robohop-slurm.sh failed"
. "$t/ok/jobs.env"
wait_jobs "$ARRAY_JOB_ID,$MERGE_JOB_ID"
for k in 0 1 2 3; do
  log=$t/ok/logs/map-${ARRAY_JOB_ID}_$k.log
  grep -q "robohop-slurm: shard $k of 4" "$log" 2>/dev/null || fail "no log of shard $k ($log)"
done
state=$(job_field "$MERGE_JOB_ID" JobState)
[ "$state" = COMPLETED ] || { cat "$t"/ok/logs/*; fail "merge job $MERGE_JOB_ID: $state"; }
[ -f "$t/ok/map.db" ] || fail "the merge job wrote no map"
ls "$t/ok/shards"
"$robohop" map --image-list "$t/images.txt" -o "$t/single.db" --threads 1 >/dev/null || fail "single robohop map failed"
"$robohop" export "$t/ok/map.db" --format edgelist -o "$t/merged.edges" >/dev/null || fail "export of the merged map"
"$robohop" export "$t/single.db" --format edgelist -o "$t/single.edges" >/dev/null || fail "export of the single map"
cmp "$t/merged.edges" "$t/single.edges" || fail "edge lists differ: merged $(wc -l < "$t/merged.edges") lines, single $(wc -l < "$t/single.edges")"
# info: everything but the session's identity (id, creation time, name) and the file.
info_of() {
  "$robohop" info "$1" --json | /usr/bin/python3 -c '
import json, sys
d = json.load(sys.stdin)
for k in ("map", "schema_version"): d.pop(k, None)
for s in d.get("sessions", []):
    for k in ("id", "created", "name", "source"): s.pop(k, None)
bo = d.get("build_options", {})
bo.pop("session_name", None)
print(json.dumps(d, sort_keys=True, indent=1))'
}
info_of "$t/ok/map.db" > "$t/merged.info" || fail "info of the merged map"
info_of "$t/single.db" > "$t/single.info" || fail "info of the single map"
diff "$t/merged.info" "$t/single.info" || fail "info differs"
echo "ok: 4 shards merged == one run ($(wc -l < "$t/single.edges") edge lines)"

# 2. A failing task cancels the merge; its log names the shard.
mkdir -p "$t/bad"
cp "$t/images.txt" "$t/bad.txt"
per=$(((n_images + 3) / 4))
victim=$((2 * per))  # the first image of shard 2 (contiguous ranges of ~n/4)
printf 'not an image\n' > "$t/bad/corrupt.jpg"
sed -i "$((victim + 1))s|.*|$t/bad/corrupt.jpg|" "$t/bad.txt"
"$submit" --image-list "$t/bad.txt" --shards 4 --work "$t/bad" -o "$t/bad/map.db" --robohop "$robohop" ||
  fail "robohop-slurm.sh failed"
. "$t/bad/jobs.env"
wait_jobs "$ARRAY_JOB_ID,$MERGE_JOB_ID"
state=$(job_field "$MERGE_JOB_ID" JobState)
reason=$(job_field "$MERGE_JOB_ID" Reason)
[ "$state" = CANCELLED ] || fail "merge job after a failed task: $state ($reason), expected CANCELLED"
[ ! -e "$t/bad/map.db" ] || fail "a merged map was written although shard 2 failed"
log=$t/bad/logs/map-${ARRAY_JOB_ID}_2.log
grep -q "robohop-slurm: shard 2 of 4 FAILED" "$log" || { cat "$log"; fail "shard 2's log does not say it failed"; }
grep -q "shard 2 of 4 FAILED" "$t/bad/logs/failed" || fail "logs/failed does not name shard 2"
for k in 0 1 3; do
  ! grep -q FAILED "$t/bad/logs/map-${ARRAY_JOB_ID}_$k.log" || fail "shard $k failed too"
done
echo "ok: shard 2 failed -> merge job $state ($reason), no map; $(grep -h FAILED "$log")"

# 3. The image repaired, the same command again: the finished shards are
#    kept (their files untouched), shard 2 is built, the merge runs, and the
#    map is the one-run map (the repaired image is the original's bytes).
cp "$(sed -n "$((victim + 1))p" "$t/images.txt")" "$t/bad/corrupt.jpg"
before=$(stat -c '%n %Y %s' "$t"/bad/shards/shard-0000[013]-of-00004.db) || fail "shards 0, 1, 3 missing after the failed run"
sleep 1  # a rebuilt file would get a later mtime
"$submit" --image-list "$t/bad.txt" --shards 4 --work "$t/bad" -o "$t/bad/map.db" --robohop "$robohop" ||
  fail "robohop-slurm.sh (rerun) failed"
. "$t/bad/jobs.env"
wait_jobs "$ARRAY_JOB_ID,$MERGE_JOB_ID"
state=$(job_field "$MERGE_JOB_ID" JobState)
[ "$state" = COMPLETED ] || { cat "$t"/bad/logs/*"$ARRAY_JOB_ID"* "$t"/bad/logs/merge-"$MERGE_JOB_ID".log; fail "merge job of the rerun: $state"; }
[ "$(stat -c '%n %Y %s' "$t"/bad/shards/shard-0000[013]-of-00004.db)" = "$before" ] ||
  fail "the rerun rebuilt a finished shard"
"$robohop" export "$t/bad/map.db" --format edgelist -o "$t/rerun.edges" >/dev/null || fail "export of the rerun's map"
cmp "$t/rerun.edges" "$t/single.edges" || fail "the rerun's map differs from the one-run map"
echo "ok: rerun after the repair: shards 0, 1, 3 kept, shard 2 built, merged map == one run"
echo "PASS"
