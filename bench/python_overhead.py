#!/usr/bin/python3
"""Python overhead of the robohop module: the same library call timed through
Python and in C++, side by side in one process, on the same objects.

  PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py --map gp.db [--nodes 1000000] [--json]

Cases (issue 11's acceptance: each within 10% of C++):
- `Planner.plan` on the Gardens Point map (200 frames, `robohop map
  ../shared/data/gardens_point/day_left -o gp.db`): every node of frame 0 to
  every node of the last frame (as `plan --from-frame 0 --to-frame 199`), and
  the first node to the last node (as `robohop bench`'s plan).
- `Planner.distances_to` on a synthetic map of --nodes nodes (50 per frame,
  simulation/synthetic_map.h, edges built), goal set = the middle frame's nodes
  (as build/bench/robohop_bench's BM_DistancesToGoal).

The C++ side is `robohop._robohop._bench`: a C++ loop over Planner::Plan /
Planner::DistancesTo with the node ids converted once, on the planner the
Python object wraps, timed with steady_clock per call. The Python side times
each `planner.plan(sources, targets)` / `planner.distances_to(goals)` call
(numpy arrays in, a PlanResult / numpy array out) with time.perf_counter.
Calls alternate between the sides one by one (so load changes on a shared
machine hit both alike); the ratio is of the medians over all calls (also of the fastest calls, less
sensitive to a loaded machine). One thread each. A tiny map shows the fixed
cost of a call: `--fixed` adds plan and distances_to on a 4-node map.
"""
import argparse
import json
import os
import statistics
import sys
import time


def side_by_side(name, py_call, cpp_call, runs, rounds):
    """runs * rounds calls per side, interleaved call by call (a Python call,
    then one C++-timed call) so that load changes on a shared machine hit
    both sides alike; medians and their ratio."""
    py_call()
    cpp_call(1)  # warm both (first touch of buffers)
    py, cpp = [], []
    for _ in range(runs * rounds):
        t0 = time.perf_counter()
        py_call()
        py.append(time.perf_counter() - t0)
        cpp += cpp_call(1)
    mp, mc = statistics.median(py), statistics.median(cpp)
    return {"case": name, "python_us": mp * 1e6, "cpp_us": mc * 1e6, "overhead_us": (mp - mc) * 1e6,
            "ratio": mp / mc, "python_min_us": min(py) * 1e6, "cpp_min_us": min(cpp) * 1e6,
            "ratio_of_minima": min(py) / min(cpp), "calls_per_side": len(py)}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--map", help="the Gardens Point map (robohop map ../shared/data/gardens_point/day_left -o gp.db)")
    p.add_argument("--nodes", type=int, default=1000000, help="synthetic map size for distances_to (0 = skip)")
    p.add_argument("--rounds", type=int, default=5, help="the number of calls is runs x rounds (see --seconds)")
    p.add_argument("--seconds", type=float, default=1.0, help="about this long per side and case")
    p.add_argument("--fixed", action="store_true", help="also time the calls on a 4-node map (the fixed cost)")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    import robohop
    from robohop import _robohop
    bench = _robohop._bench
    rows = []

    def runs_for(cpp_call):
        one = statistics.median(cpp_call(5))
        return max(3, min(2000, int(a.seconds / a.rounds / max(one, 1e-7))))

    if a.map:
        if not os.path.isfile(a.map):
            p.error(f"--map {a.map}: no such file")
        m = robohop.Map.load(a.map, masks=False, vectors=False)
        planner = robohop.Planner(m)
        last = m.num_frames - 1
        cases = [(f"plan frame 0 -> frame {last}", planner.nodes_of_frame(0), planner.nodes_of_frame(last)),
                 ("plan first node -> last node", 0, m.num_nodes - 1)]
        for name, s, t in cases:
            def cpp(runs, s=s, t=t):
                return bench.plan_seconds(planner, s, t, runs)
            runs = runs_for(cpp)
            r = side_by_side(name, lambda s=s, t=t: planner.plan(s, t), cpp, runs, a.rounds)
            r.update({"map": a.map, "nodes": m.num_nodes, "cost": planner.plan(s, t).cost})
            rows.append(r)
    else:
        print("note: no --map; the Gardens Point plan case is skipped", file=sys.stderr)
    if a.fixed:
        tiny = bench.synthetic_map(2, nodes_per_frame=2)
        planner = robohop.Planner(tiny)
        r = side_by_side("plan, 4-node map (fixed cost)", lambda: planner.plan(0, 3),
                         lambda runs: bench.plan_seconds(planner, 0, 3, runs), 5000, a.rounds)
        r.update({"map": "synthetic", "nodes": tiny.num_nodes})
        rows.append(r)
        r = side_by_side("distances_to, 4-node map (fixed cost)", lambda: planner.distances_to(3),
                         lambda runs: bench.distances_seconds(planner, 3, runs), 5000, a.rounds)
        r.update({"map": "synthetic", "nodes": tiny.num_nodes})
        rows.append(r)
    if a.nodes:
        t0 = time.perf_counter()
        frames = max(2, a.nodes // 50)
        syn = bench.synthetic_map(frames, nodes_per_frame=50, dim=8)
        planner = robohop.Planner(syn)
        goals = planner.nodes_of_frame(frames // 2)
        print(f"synthetic map of {syn.num_nodes:,} nodes in {time.perf_counter() - t0:.1f} s", file=sys.stderr)

        def cpp(runs):
            return bench.distances_seconds(planner, goals, runs)
        r = side_by_side("distances_to (goal set: middle frame)", lambda: planner.distances_to(goals), cpp,
                         runs_for(cpp), a.rounds)
        r.update({"map": "synthetic", "nodes": syn.num_nodes})
        rows.append(r)
    if a.json:
        print(json.dumps(rows, indent=1))
        return
    print("medians over all calls (min: the fastest call of each side)")
    print(f"{'case':<40} {'nodes':>9} {'Python us':>10} {'C++ us':>10} {'overhead us':>12} {'ratio':>6} "
          f"{'min ratio':>9} calls")
    for r in rows:
        print(f"{r['case']:<40} {r['nodes']:>9,} {r['python_us']:>10.1f} {r['cpp_us']:>10.1f} "
              f"{r['overhead_us']:>12.2f} {r['ratio']:>6.3f} {r['ratio_of_minima']:>9.3f} {r['calls_per_side']}")


if __name__ == "__main__":
    sys.exit(main())
