#!/usr/bin/python3
"""Loopback load test of `robohop serve` (bounded: a fixed number of requests).

Starts `robohop serve MAP --port 0` (or uses --url), then
  1. holds --concurrency API requests in flight at once (one client thread
     each, a new connection per request, a mix of /api/info, /api/frames/F,
     frame PNGs and /api/plan) for --requests requests in all, and reports
     errors, p50 / p99 latency and throughput;
  2. times --plans sequential plan requests between seeded random frame
     pairs (one keep-alive connection): the plan round trip, p50 / p99.

usage: bench/serve_load.py ROBOHOP MAP [--concurrency 200] [--requests 4000]
       [--plans 200] [--mode intra-dt] [--seed 1] [--json]
Exit code 1 when any request failed.
"""
import argparse
import http.client
import json
import random
import re
import statistics
import subprocess
import sys
import threading
import time


def percentile(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q / 100 * (len(xs) - 1))))]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("robohop")
    ap.add_argument("map")
    ap.add_argument("--url", help="use this running server (http://127.0.0.1:PORT) instead of starting one")
    ap.add_argument("--concurrency", type=int, default=200)
    ap.add_argument("--requests", type=int, default=4000)
    ap.add_argument("--plans", type=int, default=200)
    ap.add_argument("--mode", default="intra-dt")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=16, help="server worker threads")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    if not (1 <= a.concurrency <= 1000 and 1 <= a.requests <= 1000000 and 1 <= a.plans <= 100000):
        ap.error("--concurrency in [1, 1000], --requests in [1, 1e6], --plans in [1, 1e5]")

    proc = None
    if a.url:
        m = re.match(r"http://([^:/]+):(\d+)", a.url)
        host, port = m.group(1), int(m.group(2))
    else:
        proc = subprocess.Popen([a.robohop, "serve", a.map, "--port", "0", "--threads", str(a.threads)],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        m = re.search(r"http://([^/]+):(\d+)/", proc.stdout.readline())
        if not m:
            proc.kill()
            sys.exit("serve printed no address")
        host, port = m.group(1), int(m.group(2))
    try:
        def get(path, conn=None):
            c = conn or http.client.HTTPConnection(host, port, timeout=60)
            try:
                c.request("GET", path)
                r = c.getresponse()
                body = r.read()
                return r.status, body
            finally:
                if conn is None:
                    c.close()

        info = json.loads(get("/api/info")[1])
        frames = info["frames"]
        rng = random.Random(a.seed)
        paths = []
        for i in range(a.requests):
            f, g = rng.randrange(frames), rng.randrange(frames)
            paths.append(["/api/info", "/api/frames/%d" % f, "/api/frames/%d/labels.png" % f,
                          "/api/frames/%d/image.png" % f,
                          "/api/plan?from_frame=%d&to_frame=%d&mode=%s" % (f, g, a.mode)][i % 5])
        # Warm the PNG cache and the planner (first requests encode/build).
        for f in range(frames):
            get("/api/frames/%d/image.png" % f)
            get("/api/frames/%d/labels.png" % f)
        get("/api/plan?from_frame=0&to_frame=%d&mode=%s" % (frames - 1, a.mode))

        # 1. Concurrency: a.concurrency threads, each taking the next request.
        latencies, errors = [], []
        lock = threading.Lock()
        next_i = [0]
        start_gate = threading.Barrier(a.concurrency)

        def worker():
            start_gate.wait()
            while True:
                with lock:
                    i = next_i[0]
                    next_i[0] += 1
                if i >= len(paths):
                    return
                t0 = time.perf_counter()
                try:
                    status, _ = get(paths[i])
                    ok = status == 200
                except Exception as e:  # noqa: BLE001 - every failure counts
                    ok, status = False, repr(e)
                dt = time.perf_counter() - t0
                with lock:
                    latencies.append(dt)
                    if not ok:
                        errors.append((paths[i], status))

        threads = [threading.Thread(target=worker) for _ in range(a.concurrency)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wall = time.perf_counter() - t0

        # 2. Plan round trip, one request at a time on one connection.
        conn = http.client.HTTPConnection(host, port, timeout=60)
        plan_times = []
        for _ in range(a.plans):
            f, g = rng.randrange(frames), rng.randrange(frames)
            t1 = time.perf_counter()
            status, body = get("/api/plan?from_frame=%d&to_frame=%d&mode=%s" % (f, g, a.mode), conn)
            plan_times.append(time.perf_counter() - t1)
            if status != 200:
                errors.append(("plan", status))
        conn.close()
    finally:
        if proc:
            proc.terminate()
            proc.wait(timeout=30)

    ms = lambda s: round(1000 * s, 2)
    out = {
        "map": a.map, "frames": frames, "nodes": info["nodes"], "concurrency": a.concurrency,
        "requests": len(latencies), "errors": len(errors), "first_errors": errors[:5],
        "wall_s": round(wall, 3), "requests_per_s": round(len(latencies) / wall, 1),
        "latency_p50_ms": ms(percentile(latencies, 50)), "latency_p99_ms": ms(percentile(latencies, 99)),
        "latency_max_ms": ms(max(latencies)),
        "plan_mode": a.mode, "plans": len(plan_times),
        "plan_round_trip_p50_ms": ms(percentile(plan_times, 50)),
        "plan_round_trip_p99_ms": ms(percentile(plan_times, 99)),
        "plan_round_trip_mean_ms": ms(statistics.mean(plan_times)),
    }
    if a.json:
        print(json.dumps(out, indent=1))
    else:
        print("%d requests, %d at once: %d errors, p50 %.1f ms, p99 %.1f ms, max %.1f ms, %.0f requests/s"
              % (out["requests"], a.concurrency, out["errors"], out["latency_p50_ms"], out["latency_p99_ms"],
                 out["latency_max_ms"], out["requests_per_s"]))
        print("plan round trip (%s, %d plans between random frames): p50 %.2f ms, p99 %.2f ms (target p99 < 50 ms: %s)"
              % (a.mode, out["plans"], out["plan_round_trip_p50_ms"], out["plan_round_trip_p99_ms"],
                 "met" if out["plan_round_trip_p99_ms"] < 50 else "MISSED"))
    sys.exit(1 if errors else 0)


if __name__ == "__main__":
    main()
