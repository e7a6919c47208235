#!/usr/bin/env python3
"""Start-up cost of whole robohop processes: wall time and peak RSS.

Runs each command N times (default 10) and reports the median wall time and
the median peak resident set size (from wait4's rusage of that process).
Give several binaries to compare them in one run (e.g. a build before and
after a change); give a map to time `plan` on it.

  /usr/bin/python3 bench/startup.py build/bin/robohop [OLD/bin/robohop] \
      [--map gp.db] [--python build/python] [--runs 10] [--json]

Targets (issue 10, on the 2-core machine, idle): `robohop --help` at most
50 ms and 25 MB; `plan MAP --from-frame 0 --to-frame 199 --json` on the
200-frame Gardens Point map at most 150 ms. Issue 11: `/usr/bin/python3 -c
"import robohop"` (--python: the folder holding the package, put on
PYTHONPATH) at most 150 ms, shown beside `python3 -c pass` (the
interpreter's own start); whether libtorch was mapped is reported too (the
CTest python_import_loads_no_libtorch asserts it). A command that exits
non-zero (or dies by a signal) stops the run: startup.py names it, shows
its stderr and exits 1 (CTest bench_startup_fails_on_nonzero_exit).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


class CommandFailed(Exception):
    pass


def run_once(argv, env=None):
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=err, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:  # a failing command's time measures nothing
            err.seek(0)
            tail = err.read()[-2000:].decode(errors="replace").strip()
            how = f"exit status {proc.returncode}" if proc.returncode > 0 else f"signal {-proc.returncode}"
            raise CommandFailed(f"`{' '.join(argv)}` failed ({how}){': ' + tail if tail else ''}")
    return wall, usage.ru_maxrss / 1024.0  # ru_maxrss is in KiB on Linux


def measure(argv, runs, env=None):
    walls, rss = [], []
    run_once(argv, env)  # warm the page cache
    for _ in range(runs):
        w, r = run_once(argv, env)
        walls.append(w)
        rss.append(r)
    return {"command": " ".join(argv), "wall_ms": 1e3 * statistics.median(walls),
            "wall_ms_min": 1e3 * min(walls), "peak_rss_mb": statistics.median(rss)}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("binaries", nargs="*", help="robohop binaries to time (the first is the one reported first)")
    p.add_argument("--python", action="append", default=[],
                   help="a folder holding the robohop package (build/python): time `python3 -c 'import robohop'`")
    p.add_argument("--map", help="a map file for the plan command (the 200-frame Gardens Point map)")
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    if a.runs < 1:
        p.error("--runs must be >= 1")
    for b in a.binaries:
        if not os.access(b, os.X_OK):
            p.error(f"{b}: not an executable")
    if a.map and not os.path.isfile(a.map):
        p.error(f"--map {a.map}: no such file")
    if not a.binaries and not a.python:
        p.error("give robohop binaries and/or --python folders")
    for d in a.python:
        if not os.path.isfile(os.path.join(d, "robohop", "__init__.py")):
            p.error(f"--python {d}: no robohop package there (robohop/__init__.py)")
    try:
        rows = collect(a)
    except CommandFailed as e:
        print(f"startup.py: {e}", file=sys.stderr)
        return 1
    if a.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'binary':<40} {'case':<7} {'wall ms (median)':>17} {'min':>7} {'peak RSS MB':>12}")
    for r in rows:
        torch = f"  libtorch loaded: {r['libtorch_loaded']}" if "libtorch_loaded" in r else ""
        print(f"{r['binary']:<40} {r['case']:<7} {r['wall_ms']:>17.1f} {r['wall_ms_min']:>7.1f} "
              f"{r['peak_rss_mb']:>12.1f}{torch}")
    return 0


def collect(a):
    """Every measured row; CommandFailed when a command exits non-zero."""
    rows = []
    if a.python:
        r = measure([sys.executable, "-c", "pass"], a.runs)
        r.update({"binary": sys.executable, "case": "pass"})
        rows.append(r)
    for d in a.python:
        env = dict(os.environ, PYTHONPATH=os.path.abspath(d))
        r = measure([sys.executable, "-c", "import robohop"], a.runs, env)
        check = ("import robohop\nm = open('/proc/self/maps').read()\n"
                 "print(any(k in m for k in ('libtorch', 'libc10')))")
        out = subprocess.run([sys.executable, "-c", check], env=env, capture_output=True, text=True)
        r.update({"binary": f"python3 ({d})", "case": "import", "libtorch_loaded": out.stdout.strip() == "True"
                  if out.returncode == 0 else None})
        rows.append(r)
    for b in a.binaries:
        cases = [("--help", [b, "--help"])]
        if a.map:
            cases.append(("plan", [b, "plan", a.map, "--from-frame", "0", "--to-frame", "199", "--json"]))
            cases.append(("info", [b, "info", a.map, "--json"]))
        for name, argv in cases:
            r = measure(argv, a.runs)
            r.update({"binary": b, "case": name})
            rows.append(r)
    return rows


if __name__ == "__main__":
    sys.exit(main())
