#!/usr/bin/python3
"""Measures the README's start-up and first-request claims that no other
script reproduces, and prints each:

  1. the shared libraries `robohop` links (`ldd`), and how many a process
     maps once the torch and OpenCV I/O plugins are loaded (the union with
     the plugins' own `ldd`: about what the binary linked before libtorch
     and OpenCV's I/O became plugins), and with every plugin (rosbag too);
  2. mapping Gardens Point day_left (200 images of 960x540: decode + resize +
     segment + describe + edges + write, `robohop map DIR -o MAP`, both
     cores), median of --runs;
  3. the first DA-All plan of a fresh `robohop serve MAP` (it builds the
     DA-All graph) against the next one, and
  4. the first `POST /api/localize` (it aggregates the map) against the
     next one; medians over --runs fresh servers.

  /usr/bin/python3 bench/readme_claims.py build/bin/robohop \
      [--data /work/shared/data/gardens_point] [--runs 3] [--json]

Any command that exits non-zero, or any request answered other than 200,
stops it with exit status 1.
"""
import argparse
import http.client
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


class Failed(Exception):
    pass


def run(argv, **kw):
    p = subprocess.run(argv, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        raise Failed(f"`{' '.join(argv)}` exited with status {p.returncode}: {p.stderr.strip()[-2000:]}")
    return p.stdout


def ldd(path):
    libs = set()
    for line in run(["ldd", path]).splitlines():
        name = line.split()[0] if line.split() else ""
        if name and "linux-vdso" not in name:
            libs.add(os.path.basename(name))
    return libs


def plugin_files(binary):
    d = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(binary)), "..", "lib", "robohop"))
    return sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".so")) if os.path.isdir(d) else []


class Server:
    def __init__(self, binary, map_path):
        self.proc = subprocess.Popen([binary, "serve", map_path, "--port", "0"], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        m = re.search(r"http://([^/]+):(\d+)/", line)
        if not m:
            self.proc.kill()
            raise Failed(f"robohop serve printed no address: {line!r} {self.proc.stderr.read()[-2000:]}")
        self.host, self.port = m.group(1), int(m.group(2))

    def timed(self, method, path, body=None):
        c = http.client.HTTPConnection(self.host, self.port, timeout=120)
        try:
            t0 = time.perf_counter()
            c.request(method, path, body=body)
            r = c.getresponse()
            data = r.read()
            dt = time.perf_counter() - t0
        finally:
            c.close()
        if r.status != 200:
            raise Failed(f"{method} {path} answered {r.status}: {data[:500]!r}")
        return dt

    def close(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def measure(a):
    out = {"binary": os.path.abspath(a.robohop), "runs": a.runs}
    own = ldd(a.robohop)
    union, before = set(own), set(own)
    plugins = plugin_files(a.robohop)
    for p in plugins:
        libs = ldd(p) | {os.path.basename(p)}
        union |= libs
        if "rosbag" not in os.path.basename(p):  # the binary never linked ROS
            before |= libs
    out["shared_libraries"] = len(own)
    out["shared_libraries_with_torch_and_opencv_io"] = len(before)
    out["shared_libraries_with_all_plugins"] = len(union)
    out["plugins"] = [os.path.basename(p) for p in plugins]

    left = os.path.join(a.data, "day_left")
    right = os.path.join(a.data, "day_right")
    if not os.path.isdir(left):
        raise Failed(f"--data {a.data}: no day_left folder")
    images = sorted(f for f in os.listdir(left) if f.lower().endswith((".jpg", ".png")))
    with tempfile.TemporaryDirectory() as tmp:
        walls = []
        gp = os.path.join(tmp, "gp.db")
        for i in range(a.runs):
            path = os.path.join(tmp, f"gp{i}.db")
            t0 = time.perf_counter()
            run([a.robohop, "map", left, "-o", path])
            walls.append(time.perf_counter() - t0)
            if i == 0:
                os.rename(path, gp)
            else:
                os.remove(path)
        out["map_gardens_point"] = {"images": len(images), "seconds_median": statistics.median(walls),
                                    "seconds": walls}
        info = json.loads(run([a.robohop, "info", gp, "--json"]))
        last = info["frames"] - 1
        query_dir = right if os.path.isdir(right) else left
        query = os.path.join(query_dir, sorted(os.listdir(query_dir))[len(images) // 2])
        with open(query, "rb") as f:
            query_bytes = f.read()
        plan = f"/api/plan?from_frame=0&to_frame={last}&mode=da-all"
        rows = {"plan_first": [], "plan_next": [], "localize_first": [], "localize_next": []}
        for _ in range(a.runs):
            s = Server(a.robohop, gp)
            try:
                rows["plan_first"].append(s.timed("GET", plan))
                rows["plan_next"].append(s.timed("GET", plan))
                rows["localize_first"].append(s.timed("POST", "/api/localize", query_bytes))
                rows["localize_next"].append(s.timed("POST", "/api/localize", query_bytes))
            finally:
                s.close()
        out["serve"] = {k: statistics.median(v) for k, v in rows.items()}
        out["serve"]["query_image"] = query
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("robohop")
    ap.add_argument("--data", default=os.path.normpath(os.path.join(HERE, "..", "..", "shared", "data",
                                                                    "gardens_point")))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    if a.runs < 1:
        ap.error("--runs must be >= 1")
    if not os.access(a.robohop, os.X_OK):
        ap.error(f"{a.robohop}: not an executable")
    try:
        r = measure(a)
    except Failed as e:
        print(f"readme_claims.py: {e}", file=sys.stderr)
        return 1
    if a.json:
        print(json.dumps(r, indent=1))
        return 0
    s = r["serve"]
    m = r["map_gardens_point"]
    print(f"shared libraries linked by {r['binary']}: {r['shared_libraries']}; with the torch and OpenCV I/O "
          f"plugins loaded (what it linked before they were plugins): "
          f"{r['shared_libraries_with_torch_and_opencv_io']}; with every plugin ({', '.join(r['plugins'])}): "
          f"{r['shared_libraries_with_all_plugins']}")
    print(f"map Gardens Point day_left ({m['images']} images): {m['seconds_median']:.2f} s "
          f"(median of {r['runs']}: {', '.join(f'{w:.2f}' for w in m['seconds'])})")
    print(f"serve, first DA-All plan (frame 0 to the last): {s['plan_first']:.3f} s (the next: {s['plan_next']:.3f} s)")
    print(f"serve, first POST /api/localize: {s['localize_first']:.3f} s (the next: {s['localize_next']:.3f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
