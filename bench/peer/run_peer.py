#!/usr/bin/python3
"""Runs robohop and the authors' Python stack (peer_ops.py) on the same maps
and prints, per operation and map, both times and the ratio.

For each map: `robohop bench` times robohop's operations (one thread) and
saves the map file; `robohop export --format npz` exports it; peer_ops.py
times networkx / scipy / numpy on the export (one BLAS thread). Results are
cross-checked (edges, plan cost, distances, retrieval hits) and disagreements
are flagged in the table.

Maps: Gardens Point day_left (built once with `robohop map`, needs
../shared/data) and synthetic maps (`--sizes`, default 10k, 100k, 1M nodes).

robohop is also timed through its Python module (robohop_py_ops.py, on the
same map file; --python-path, default build/python; skipped with a note when
the package is not there): plan and distances-to-goal against networkx.

Example (from the repository root, after building bin/robohop):
  /usr/bin/python3 bench/peer/run_peer.py --robohop build/bin/robohop
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))

# (label, robohop bench operation, peer_ops operation)
OPERATIONS = [
    ("plan (single pair)", "plan_intra-dt", "plan"),
    ("distances to goal set", "distances_to_goal", "distances_to_goal"),
    ("graph build for planning", "planner_build_intra-dt", "graph_build"),
    ("build intra+inter edges", "build_edges", "build_edges"),
    ("aggregate 2 layers", "aggregate_2_layers", "aggregate_2_layers"),
    ("retrieval (1 frame vs map)", "retrieval", "retrieval"),
    ("all-pairs precompute", None, "all_pairs_precompute"),
]
# Python-only variants shown for reference, against the same robohop time.
REFERENCE = [
    ("plan, nx.shortest_path", "plan_intra-dt", "plan_shortest_path"),
    ("plan, nx.astar_path", "plan_intra-dt", "plan"),
    ("aggregate 2 layers, numpy dense", "aggregate_2_layers", "aggregate_2_layers_dense"),
]


def run(cmd, **kw):
    print("+ " + " ".join(cmd), file=sys.stderr, flush=True)
    return subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True, **kw).stdout


def checks(ours, peer):
    """Per operation, whether both sides computed the same result."""
    o = {op["name"]: op["result"] for op in ours["operations"]}
    p = {k: v["result"] for k, v in peer["operations"].items()}
    out = {}
    out["build_edges"] = (o["build_edges"]["inter_edges"] == p["build_edges"]["inter_edges"]
                          and o["build_edges"]["intra_edges"] == p["build_edges"]["intra_edges"]
                          and p["build_edges"]["inter_match_stored"] and p["build_edges"]["intra_match_stored"])
    out["aggregate_2_layers"] = abs(o["aggregate_2_layers"]["h2_sum"] - p["aggregate_2_layers"]["h2_sum"]) <= \
        1e-4 * max(1.0, abs(p["aggregate_2_layers"]["h2_sum"])) + 1e-3
    out["plan"] = o["plan_intra-dt"]["cost"] == p["plan"]["cost"]
    out["distances_to_goal"] = all(o["distances_to_goal"][k] == p["distances_to_goal"][k]
                                   for k in ("reached", "sum", "max", "source"))
    out["graph_build"] = True
    hits_o, hits_p = o["retrieval"]["hits"], p["retrieval"]["hits"]
    out["retrieval"] = sum(a == b for a, b in zip(hits_o, hits_p)) == len(hits_o) == len(hits_p)
    out["all_pairs_precompute"] = True
    if "plan_shortest_path" in p:
        out["plan_shortest_path"] = o["plan_intra-dt"]["cost"] == p["plan_shortest_path"]["cost"]
    if "aggregate_2_layers_dense" in p:
        out["aggregate_2_layers_dense"] = abs(o["aggregate_2_layers"]["h2_sum"] - p["aggregate_2_layers_dense"]["h2_sum"]) \
            <= 1e-4 * max(1.0, abs(p["aggregate_2_layers_dense"]["h2_sum"])) + 1e-3
    return out


def contracted_checks(ours, peer):
    """The contracted-graph searches against robohop's plan and distances."""
    o = {op["name"]: op["result"] for op in ours["operations"]}
    p = {k: v["result"] for k, v in peer["operations"].items()}
    out = {}
    if "contracted_plan_scipy_dijkstra" in p:
        out["contracted_plan_scipy_dijkstra"] = o["plan_intra-dt"]["cost"] == p["contracted_plan_scipy_dijkstra"]["cost"]
    for lib in ("scipy", "igraph"):
        if "contracted_plan_" + lib not in p:
            continue
        out["contracted_plan_" + lib] = o["plan_intra-dt"]["cost"] == p["contracted_plan_" + lib]["cost"]
        out["contracted_distances_" + lib] = all(
            o["distances_to_goal"][k] == p["contracted_distances_" + lib][k] for k in ("reached", "sum", "max", "source"))
    return out


def bench_map(args, label, bench_args, work):
    slug = label.lower().replace(" ", "_")
    db = os.path.join(work, slug + ".db")
    npz = os.path.join(work, slug + ".npz")
    for f in (db, npz):
        if os.path.exists(f) and bench_args[0] == "--synthetic-nodes":
            os.remove(f)
    save = ["--save-map", db] if bench_args[0] == "--synthetic-nodes" else []
    dim = ["--dim", str(args.dim)] if args.dim and bench_args[0] == "--synthetic-nodes" else []
    ours = json.loads(run([args.robohop, "bench", *bench_args, *dim, *save, "--json",
                           "--min-seconds", str(args.min_seconds)]))
    src = db if save else bench_args[1]
    run([args.robohop, "export", src, "-o", npz, "--format", "npz"])
    inputs = ours["inputs"]
    peer_cmd = [sys.executable, os.path.join(HERE, "peer_ops.py"), npz,
                "--window", str(inputs["inter_window"]), "--threshold", repr(inputs["inter_threshold"]),
                "--min-seconds", str(args.min_seconds), "--allpairs-budget", str(args.allpairs_budget)]
    if not inputs["fallback_edge"]:
        peer_cmd.append("--no-fallback")
    if inputs["close_loop"]:
        peer_cmd.append("--close-loop")
    if args.contracted_only:
        peer_cmd.append("--contracted-only")
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    peer = json.loads(run(peer_cmd, env=env))
    py = None
    if args.contracted_only:
        if not args.keep:
            for f in (npz, db if save else None):
                if f and os.path.exists(f):
                    os.remove(f)
        return {"label": label, "ours": ours, "peer": peer, "checks": contracted_checks(ours, peer),
                "contracted_only": True}
    if args.python_path:
        py_env = dict(env, PYTHONPATH=os.path.abspath(args.python_path))
        py = json.loads(run([sys.executable, os.path.join(HERE, "robohop_py_ops.py"), src,
                             "--min-seconds", str(args.min_seconds)], env=py_env))
    if not args.keep:
        for f in (npz, db if save else None):
            if f and os.path.exists(f):
                os.remove(f)
    out = {"label": label, "ours": ours, "peer": peer, "checks": {**checks(ours, peer), **contracted_checks(ours, peer)}}
    if py:
        out["python_module"] = py
        out["checks"]["python_plan"] = py["operations"]["plan"]["result"]["cost"] == peer["operations"]["plan"]["result"]["cost"]
        out["checks"]["python_distances_to_goal"] = all(
            py["operations"]["distances_to_goal"]["result"][k] == peer["operations"]["distances_to_goal"]["result"][k]
            for k in ("reached", "sum", "max", "source"))
    return out


def fmt_ms(seconds):
    """Milliseconds; minutes or hours (with the unit) for very long times."""
    ms = seconds * 1e3
    if ms >= 3.6e6:
        return f"{ms / 3.6e6:,.1f} h"
    if ms >= 1e5:
        return f"{ms / 6e4:,.1f} min"
    return f"{ms:,.3f}" if ms < 10 else f"{ms:,.1f}"


def table(results, operations, best_plan=False):
    rows = ["| operation | map | nodes | robohop [ms] | Python [ms] | Python / robohop | same result |",
            "|---|---|---:|---:|---:|---:|:-:|"]
    for label, ours_op, peer_op in operations:
        for r in results:
            if peer_op not in r["peer"]["operations"]:
                continue
            po = r["peer"]["operations"][peer_op]
            n = r["ours"]["map"]["nodes"]
            note = ""
            if best_plan and peer_op == "plan" and "plan_shortest_path" in r["peer"]["operations"]:
                # The faster of the two networkx single-pair calls.
                alt = r["peer"]["operations"]["plan_shortest_path"]
                if alt["seconds"] < po["seconds"]:
                    po = alt
            if peer_op in ("plan", "plan_shortest_path"):
                note = " (" + po["result"]["method"].split(" ")[0] + ")"
            if peer_op == "aggregate_2_layers":
                note = " (scipy.sparse)"
            if peer_op == "all_pairs_precompute":
                k = po["result"]["sources_timed"]
                note = f" (extrapolated from {k} random source{'s' if k > 1 else ''})" \
                    if po["result"]["extrapolated"] else ""
                rows.append(f"| {label} | {r['label']} | {n:,} | none needed | {fmt_ms(po['seconds'])}{note} "
                            f"| - | - |")
                continue
            oo = next(op for op in r["ours"]["operations"] if op["name"] == ours_op)
            ratio = po["seconds"] / max(oo["seconds"], 1e-12)
            ok = "yes" if r["checks"][peer_op] else "**no**"
            rows.append(f"| {label} | {r['label']} | {n:,} | {fmt_ms(oo['seconds'])} | "
                        f"{fmt_ms(po['seconds'])}{note} | {ratio:,.1f}x | {ok} |")
    return "\n".join(rows)


def contracted_table(results, clock="seconds"):
    """robohop's plan and distances against igraph's and scipy's BFS on the
    contracted graph, and each side's setup. clock: "seconds" (wall, the
    fastest run) or "cpu_seconds" (the least thread CPU time of a run)."""
    rows = ["| operation | map | nodes | components | robohop [ms] | scipy [ms] | scipy / robohop | "
            "igraph [ms] | igraph / robohop | same result |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|:-:|"]
    setup = ["| setup | map | nodes | robohop: Planner [ms] | contraction (scipy + numpy) [ms] | scipy CSR [ms] | "
             "igraph Graph [ms] | igraph Graph + goal vertex [ms] |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for label, ours_op, peer_op in (("plan (single pair)", "plan_intra-dt", "plan"),
                                    ("plan, scipy Dijkstra (unweighted)", "plan_intra-dt", "plan_dijkstra"),
                                    ("distances to goal set", "distances_to_goal", "distances")):
        for r in results:
            po = r["peer"]["operations"]
            if "contracted_" + peer_op.split("_")[0] + "_scipy" + ("_dijkstra" if "dijkstra" in peer_op else "") \
                    not in po:
                continue
            if peer_op == "plan_dijkstra":
                oo = next(op for op in r["ours"]["operations"] if op["name"] == ours_op)
                key = "contracted_plan_scipy_dijkstra"
                comps = po["contract_setup"]["result"]["components"]
                rows.append(f"| {label} | {r['label']} | {r['ours']['map']['nodes']:,} | {comps:,} | "
                            f"{fmt_ms(oo[clock])} | {fmt_ms(po[key][clock])} | "
                            f"{po[key][clock] / max(oo[clock], 1e-12):,.1f}x | - | - | "
                            f"{'yes' if r['checks'][key] else '**no**'} |")
                continue
            oo = next(op for op in r["ours"]["operations"] if op["name"] == ours_op)
            cells = []
            ok = True
            for lib in ("scipy", "igraph"):
                key = "contracted_" + peer_op + "_" + lib
                if key in po:
                    cells.append(f"{fmt_ms(po[key][clock])} | {po[key][clock] / max(oo[clock], 1e-12):,.1f}x")
                    ok = ok and r["checks"][key]
                else:
                    cells.append("- | -")
            comps = po["contract_setup"]["result"]["components"]
            rows.append(f"| {label} | {r['label']} | {r['ours']['map']['nodes']:,} | {comps:,} | "
                        f"{fmt_ms(oo[clock])} | {' | '.join(cells)} | {'yes' if ok else '**no**'} |")
    for r in results:
        po = r["peer"]["operations"]
        if "contract_setup" not in po:
            continue
        oo = next(op for op in r["ours"]["operations"] if op["name"] == "planner_build_intra-dt")
        cell = lambda k: fmt_ms(po[k][clock]) if k in po else "-"  # noqa: E731
        setup.append(f"| graph for plans | {r['label']} | {r['ours']['map']['nodes']:,} | {fmt_ms(oo[clock])} | "
                     f"{cell('contract_setup')} | {cell('contracted_setup_scipy')} | {cell('contracted_setup_igraph')} | "
                     f"{cell('contracted_setup_igraph_goal_vertex')} |")
    if len(rows) == 2:
        return ""
    return "\n".join(rows) + "\n\n" + "\n".join(setup)


def python_module_table(results):
    """robohop through `import robohop` against networkx, beside robohop bench's C++ time."""
    rows = ["| operation | map | nodes | robohop via Python [ms] | robohop C++ [ms] | networkx [ms] | "
            "networkx / robohop via Python | same result |",
            "|---|---|---:|---:|---:|---:|---:|:-:|"]
    for label, ours_op, op in (("plan (single pair)", "plan_intra-dt", "plan"),
                               ("distances to goal set", "distances_to_goal", "distances_to_goal")):
        for r in results:
            if "python_module" not in r:
                continue
            py = r["python_module"]["operations"][op]
            po = r["peer"]["operations"][op]
            if op == "plan" and "plan_shortest_path" in r["peer"]["operations"]:
                alt = r["peer"]["operations"]["plan_shortest_path"]
                po = alt if alt["seconds"] < po["seconds"] else po  # the faster networkx call
            oo = next(o for o in r["ours"]["operations"] if o["name"] == ours_op)
            ok = "yes" if r["checks"]["python_" + ("plan" if op == "plan" else op)] else "**no**"
            rows.append(f"| {label} | {r['label']} | {r['ours']['map']['nodes']:,} | {fmt_ms(py['seconds'])} | "
                        f"{fmt_ms(oo['seconds'])} | {fmt_ms(po['seconds'])} | "
                        f"{po['seconds'] / max(py['seconds'], 1e-12):,.1f}x | {ok} |")
    return "\n".join(rows) if len(rows) > 2 else ""


def scale_tables(results):
    """robohop's side alone: time and memory per node of every operation, and
    the map's file and memory per node, for each synthetic map."""
    syn = [r for r in results if r["label"].startswith("synthetic")]
    if not syn:
        return ""
    names = [op["name"] for op in syn[0]["ours"]["operations"]]
    head = "| operation | " + " | ".join(f"{r['label'][10:]}: ms | ns/node" for r in syn) + " |"
    rows = [head, "|---|" + "---:|---:|" * len(syn)]
    for name in names:
        cells = []
        for r in syn:
            op = next(o for o in r["ours"]["operations"] if o["name"] == name)
            cells.append(f"{fmt_ms(op['seconds'])} | {op['seconds_per_node'] * 1e9:,.1f}")
        rows.append(f"| {name} | " + " | ".join(cells) + " |")
    out = "\n".join(rows) + "\n\n"
    head = "| memory [bytes per node] | " + " | ".join(r["label"][10:] for r in syn) + " |"
    rows = [head, "|---|" + "---:|" * len(syn)]
    m = [r["ours"]["map"] for r in syn]
    rows.append("| map file | " + " | ".join(f"{x['file_bytes_per_node']:,.0f}" for x in m) + " |")
    rows.append("| map in memory | " + " | ".join(f"{x['in_memory_bytes_per_node']:,.0f}" for x in m) + " |")
    rows.append("| process peak RSS | " + " | ".join(f"{r['ours']['peak_rss_bytes_per_node']:,.0f}" for r in syn) + " |")
    for name in names:
        cells = []
        for r in syn:
            op = next(o for o in r["ours"]["operations"] if o["name"] == name)
            cells.append(f"{op['peak_rss_delta_bytes_per_node']:,.1f}")
        rows.append(f"| peak RSS increase: {name} | " + " | ".join(cells) + " |")
    return out + "\n".join(rows)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--robohop", default=os.environ.get("ROBOHOP_BIN", os.path.join(REPO, "build/bin/robohop")),
                   help="robohop binary (default: $ROBOHOP_BIN or build/bin/robohop)")
    p.add_argument("--work", default="/tmp/robohop_peer", help="folder for maps and exports")
    p.add_argument("--sizes", default="10000,100000,1000000", help="synthetic map sizes (nodes), comma separated")
    p.add_argument("--gp-images", default=os.path.join(REPO, "..", "shared", "data", "gardens_point", "day_left"),
                   help="Gardens Point images to map (skipped when absent)")
    p.add_argument("--no-gp", action="store_true", help="skip the Gardens Point map")
    p.add_argument("--min-seconds", type=float, default=0.3, help="repeat fast operations until this long")
    p.add_argument("--allpairs-budget", type=float, default=3.0,
                   help="seconds of single-source Dijkstras per map for the all-pairs extrapolation")
    p.add_argument("--keep", action="store_true", help="keep the map files and exports")
    p.add_argument("--python-path", default=os.path.join(REPO, "build", "python"),
                   help="folder holding the robohop Python package (build/python); '' to skip the module")
    p.add_argument("--contracted-only", action="store_true",
                   help="only plan and distances against igraph's and scipy's BFS on the contracted graph "
                        "(no networkx, no Python module)")
    p.add_argument("--dim", type=int, default=0,
                   help="descriptor dimension of the synthetic maps (default: robohop bench's)")
    p.add_argument("--json", help="also write all results to this JSON file")
    p.add_argument("--from-json", help="print the tables of a previous --json run instead of running")
    args = p.parse_args()
    t0 = time.time()
    if args.from_json:
        with open(args.from_json) as f:
            print_tables(json.load(f), time.time() - t0)
        return
    os.makedirs(args.work, exist_ok=True)
    if args.python_path and not os.path.isfile(os.path.join(args.python_path, "robohop", "__init__.py")):
        print(f"note: no robohop package in {args.python_path}; skipping the Python module", file=sys.stderr)
        args.python_path = ""
    results = []
    if not args.no_gp and os.path.isdir(args.gp_images):
        gp = os.path.join(args.work, "gardens_point.db")
        if not os.path.exists(gp):
            run([args.robohop, "map", args.gp_images, "-o", gp, "--json"])
        results.append(bench_map(args, "Gardens Point", ["--map", gp], args.work))
    elif not args.no_gp:
        print(f"note: {args.gp_images} is absent; skipping the Gardens Point map", file=sys.stderr)
    for n in [int(s) for s in args.sizes.split(",") if s]:
        label = f"synthetic {n // 1000}k" if n < 1000000 else f"synthetic {n // 1000000}M"
        results.append(bench_map(args, label, ["--synthetic-nodes", str(n)], args.work))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    print_tables(results, time.time() - t0)


def print_tables(results, seconds):
    contracted = contracted_table(results)
    cpu = all("cpu_seconds" in op for r in results for op in r["ours"]["operations"]) and \
        all("cpu_seconds" in v for r in results for k, v in r["peer"]["operations"].items() if k.startswith("contract"))
    if results and all(r.get("contracted_only") for r in results):
        print("Wall time, the fastest run:\n")
        print(contracted)
        if cpu:
            print("\nThread CPU time, the least of the runs (preemption by other jobs left out):\n")
            print(contracted_table(results, "cpu_seconds"))
        peer = results[0]["peer"]
        print(f"\nrobohop: one thread. Python {peer.get('python')}, scipy {peer.get('scipy')}, "
              f"igraph {peer.get('igraph')}. Wall time {seconds:.0f} s.")
        return
    print(table(results, OPERATIONS, best_plan=True))
    if contracted:
        print("\nPlans and distances on the contracted graph (0-cost components as one vertex), "
              "robohop against igraph's and scipy's BFS:\n")
        print(contracted)
    pm = python_module_table(results)
    if pm:
        print("\nrobohop through its Python module (`import robohop`) against networkx:\n")
        print(pm)
    print("\nPython-only variants, for reference:\n")
    print(table(results, REFERENCE))
    scale = scale_tables(results)
    if scale:
        print("\nrobohop alone (robohop bench), per synthetic map size:\n")
        print(scale)
    peer = results[0]["peer"] if results else {}
    print(f"\nrobohop: one thread. Python {peer.get('python')}, numpy {peer.get('numpy')}, scipy {peer.get('scipy')}, "
          f"networkx {peer.get('networkx')}, OPENBLAS_NUM_THREADS=1. Wall time {seconds:.0f} s.")


if __name__ == "__main__":
    main()
