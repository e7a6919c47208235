#!/usr/bin/python3
"""robohop through its Python module, on the same map file and with the same
inputs as peer_ops.py (networkx) and `robohop bench`: plan from the first node
of frame 0 to the last node of the last frame; distances from every node to
the goal set = the last frame's nodes. Prints JSON like peer_ops.py's.

  PYTHONPATH=build/python /usr/bin/python3 bench/peer/robohop_py_ops.py MAP.db [--min-seconds 0.3]

Times are of the Python calls (`Planner.plan`, `Planner.distances_to`: numpy
in, a PlanResult / numpy array out), one thread, policy of timing.py.
"""
import argparse
import json
import sys
import time

from timing import measure

import robohop


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("map", help="a robohop map file (robohop map / robohop bench --save-map)")
    p.add_argument("--min-seconds", type=float, default=0.5, help="repeat fast operations until this long")
    a = p.parse_args()
    ops = {}

    def record(name, measured, **result):
        s, r, _, med, first = measured
        ops[name] = {"seconds": s, "median_seconds": med, "first_seconds": first, "runs": r, "result": result}

    t0 = time.perf_counter()
    m = robohop.Map.load(a.map, masks=False, vectors=False)
    load_s = time.perf_counter() - t0
    measured = measure(lambda: robohop.Planner(m), a.min_seconds)
    planner = measured[2]
    record("planner_build", measured, nodes=m.num_nodes)
    last = m.num_frames - 1
    source, target = 0, int(planner.nodes_of_frame(last)[-1])
    measured = measure(lambda: planner.plan(source, target), a.min_seconds)
    plan = measured[2]
    record("plan", measured, method="robohop.Planner.plan (0-1 BFS)", cost=int(plan.cost),
           path_nodes=len(plan.nodes))
    goals = planner.nodes_of_frame(last)
    measured = measure(lambda: planner.distances_to(goals), a.min_seconds)
    d = measured[2]
    reached = d >= 0
    record("distances_to_goal", measured, reached=int(reached.sum()), sum=int(d[reached].sum()),
           max=int(d[reached].max()), source=int(d[source]))
    print(json.dumps({"map": a.map, "nodes": m.num_nodes, "frames": m.num_frames, "load_seconds": load_s,
                      "python": sys.version.split()[0], "robohop": robohop.__version__, "operations": ops}))


if __name__ == "__main__":
    main()
