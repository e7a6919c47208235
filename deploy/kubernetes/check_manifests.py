#!/usr/bin/python3
"""CTest kubernetes_manifests: the Kubernetes manifests of a sharded build
parse and fit together (no cluster needed; kubectl is not used).

  check_manifests.py [FOLDER]   (default: this script's folder)

Checks: every file parses as YAML (PyYAML); map-job.yaml is a batch/v1 Job
in Indexed completion mode whose `completions` equals the N of the
container's `--shard auto/N`, running `robohop map --image-list ... -o ...`
with restartPolicy Never; merge-job.yaml runs `robohop merge --shards` on
the map Job's -o folder; both mount the claim pvc.yaml declares
(ReadWriteMany) at a path holding every path their commands name.
Exit 0 ok, 1 a broken rule (each one printed), 77 PyYAML missing.
"""
import os
import sys

try:
    import yaml
except ImportError:
    print("SKIPPED: PyYAML not found (Debian: python3-yaml)")
    sys.exit(77)

folder = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
errors = []


def check(ok, message):
    if not ok:
        errors.append(message)
    return ok


def load(name):
    path = os.path.join(folder, name)
    try:
        with open(path) as f:
            docs = [d for d in yaml.safe_load_all(f) if d is not None]
    except (OSError, yaml.YAMLError) as e:
        errors.append(f"{name}: {e}")
        return None
    if check(len(docs) == 1, f"{name}: one document expected, found {len(docs)}"):
        return docs[0]
    return None


def flag(command, name):
    """The value after `name` in a command list (None when absent)."""
    for i, arg in enumerate(command[:-1]):
        if arg == name:
            return command[i + 1]
    return None


def pod_of(name, job):
    check(job.get("apiVersion") == "batch/v1", f"{name}: apiVersion must be batch/v1")
    check(job.get("kind") == "Job", f"{name}: kind must be Job")
    pod = job.get("spec", {}).get("template", {}).get("spec", {})
    check(pod.get("restartPolicy") == "Never", f"{name}: restartPolicy must be Never (a failed shard is a failed index)")
    containers = pod.get("containers", [])
    if not check(len(containers) == 1, f"{name}: one container expected"):
        return pod, {}, []
    command = [str(a) for a in containers[0].get("command", [])]
    return pod, containers[0], command


def mounted(name, pod, container, claim, paths):
    volumes = {v.get("name"): v for v in pod.get("volumes", [])}
    mounts = container.get("volumeMounts", [])
    roots = []
    for m in mounts:
        v = volumes.get(m.get("name"))
        check(v is not None, f"{name}: volumeMount {m.get('name')} names no volume")
        if v and v.get("persistentVolumeClaim", {}).get("claimName") == claim:
            roots.append(m.get("mountPath", "").rstrip("/") + "/")
    if not check(roots, f"{name}: no volume mounts the claim {claim}"):
        return
    for p in paths:
        check(p is not None and any(p.startswith(r) for r in roots),
              f"{name}: {p} is not on the shared volume ({', '.join(roots)})")


pvc = load("pvc.yaml")
map_job = load("map-job.yaml")
merge_job = load("merge-job.yaml")
claim = None
if pvc:
    check(pvc.get("kind") == "PersistentVolumeClaim", "pvc.yaml: kind must be PersistentVolumeClaim")
    check("ReadWriteMany" in pvc.get("spec", {}).get("accessModes", []),
          "pvc.yaml: accessModes must hold ReadWriteMany (every pod mounts it)")
    claim = pvc.get("metadata", {}).get("name")
shards_dir = None
if map_job:
    spec = map_job.get("spec", {})
    check(spec.get("completionMode") == "Indexed", "map-job.yaml: completionMode must be Indexed (JOB_COMPLETION_INDEX)")
    n = spec.get("completions")
    check(isinstance(n, int) and n >= 1, f"map-job.yaml: completions must be a whole number >= 1, got {n!r}")
    p = spec.get("parallelism", 1)
    check(isinstance(p, int) and 1 <= p, f"map-job.yaml: parallelism must be >= 1, got {p!r}")
    pod, container, command = pod_of("map-job.yaml", map_job)
    check(command[:2] == ["robohop", "map"], f"map-job.yaml: the command must be robohop map, got {command[:2]}")
    shard = flag(command, "--shard")
    check(shard == f"auto/{n}", f"map-job.yaml: --shard must be auto/{n} (completions), got {shard!r}")
    images = flag(command, "--image-list")
    check(images is not None, "map-job.yaml: robohop map needs --image-list")
    shards_dir = flag(command, "-o")
    check(shards_dir is not None, "map-job.yaml: robohop map needs -o (the shards folder)")
    if claim:
        mounted("map-job.yaml", pod, container, claim, [images, shards_dir])
if merge_job:
    pod, container, command = pod_of("merge-job.yaml", merge_job)
    check(command[:2] == ["robohop", "merge"], f"merge-job.yaml: the command must be robohop merge, got {command[:2]}")
    given = flag(command, "--shards")
    check(given == shards_dir, f"merge-job.yaml: --shards must be the map Job's -o {shards_dir!r}, got {given!r}")
    out = flag(command, "-o")
    check(out is not None, "merge-job.yaml: robohop merge needs -o (the merged map)")
    check(merge_job.get("spec", {}).get("completionMode", "NonIndexed") == "NonIndexed",
          "merge-job.yaml: the merge is one pod, not Indexed")
    if claim:
        mounted("merge-job.yaml", pod, container, claim, [given, out])

for e in errors:
    print("FAIL:", e)
if errors:
    sys.exit(1)
print(f"ok: pvc.yaml, map-job.yaml (Indexed, {map_job['spec']['completions']} shards), merge-job.yaml")
