#!/usr/bin/python3
"""The RoboHop authors' way of running the map operations, in Python.

The released RoboHop code plans with networkx (Dijkstra, plus an all-pairs
path-length matrix it precomputes for every map), builds Delaunay edges with
scipy and aggregates with numpy. This script does the same operations over a
map exported by `robohop export MAP -o MAP.npz` and prints their times as
JSON, with results that run_peer.py checks against robohop's.

Inputs follow `robohop bench`'s conventions: plan from the first node of
frame 0 to the last node of the last frame; goal set = the nodes of the last
frame; retrieval queries = the segments of frame (F - 1) // 2.

One thread: the BLAS thread count is pinned to 1 before numpy loads (set
OPENBLAS_NUM_THREADS yourself to override). Debian packages: python3-numpy,
python3-scipy, python3-networkx; python3-igraph for igraph's BFS on the
contracted graph (left out without it).

The contracted graph (issue 28): the graph robohop's planner searches, each
component of the 0-weight edges one vertex and the unit edges between them
deduplicated (same costs and distances as the map's graph). igraph's and
scipy's BFS on it are timed with their setup (contraction, graph build)
apart.
"""
import argparse
import json
import os
import resource
import sys
import time

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import networkx as nx  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.sparse as sp  # noqa: E402
import scipy.sparse.csgraph as csgraph  # noqa: E402
from scipy.spatial import Delaunay, QhullError  # noqa: E402

try:  # Debian: python3-igraph (not needed by any test; bench/peer only)
    import igraph  # noqa: E402
except ImportError:  # the contracted-graph rows of igraph are left out
    igraph = None

from timing import measure, measure_both  # noqa: E402


def frame_offsets(nodes_frame, num_frames):
    counts = np.bincount(nodes_frame, minlength=num_frames)
    return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)


def delaunay_pairs(xy):
    """Undirected Delaunay edges (i < j) of 2-D points with scipy; three or
    fewer points (or a degenerate set Qhull refuses) give the complete graph
    or, for collinear points, a chain in sorted order."""
    n = len(xy)
    if n < 2:
        return np.empty((0, 2), np.int64)
    if n <= 3:
        i, j = np.triu_indices(n, 1)
        return np.stack([i, j], 1)
    try:
        tri = Delaunay(xy)
    except QhullError:
        order = np.lexsort((xy[:, 1], xy[:, 0]))
        pairs = np.stack([order[:-1], order[1:]], 1)
        return np.sort(pairs, 1)
    s = tri.simplices
    pairs = np.concatenate([s[:, [0, 1]], s[:, [1, 2]], s[:, [0, 2]]])
    pairs.sort(1)
    return np.unique(pairs, axis=0)


def build_edges(z, offsets, window, threshold, fallback, close_loop):
    """Intra (scipy Delaunay per frame) and inter (Eq. 1: per frame pair, a
    numpy GEMM and a row argmax above theta, with the fallback edge)."""
    xy, desc = z["nodes_xy"], z["descriptors"]
    num_frames = len(offsets) - 1
    intra = []
    for f in range(num_frames):
        lo, hi = offsets[f], offsets[f + 1]
        intra.append(delaunay_pairs(xy[lo:hi]) + lo)
    inter = []

    def associate(t, tp, fb):
        a0, a1, b0, b1 = offsets[t], offsets[t + 1], offsets[tp], offsets[tp + 1]
        if a1 == a0 or b1 == b0:
            return
        s = desc[a0:a1] @ desc[b0:b1].T
        j = s.argmax(1)
        best = s[np.arange(len(j)), j]
        keep = best > threshold
        if keep.any():
            inter.append(np.stack([np.nonzero(keep)[0] + a0, j[keep] + b0], 1))
        elif fb:
            i, jj = np.unravel_index(s.argmax(), s.shape)
            inter.append(np.array([[i + a0, jj + b0]]))

    for tp in range(1, num_frames):
        for d in range(1, window + 1):
            if tp - d >= 0:
                associate(tp - d, tp, fallback and d == 1)
    if close_loop:
        for d in range(1, window + 1):
            if num_frames - d <= window:
                continue
            for t in range(num_frames - d, num_frames):
                associate(t, t + d - num_frames, fallback and d == 1)
    intra = np.concatenate(intra) if intra else np.empty((0, 2), np.int64)
    inter = np.concatenate(inter) if inter else np.empty((0, 2), np.int64)
    inter.sort(1)
    inter = np.unique(inter, axis=0)
    return intra, inter


def normalized_adjacency(n, edges):
    """D~^-1 (A + I) as scipy CSR, A binary (repeated pairs count once)."""
    rows = np.concatenate([edges[:, 0], edges[:, 1], np.arange(n)])
    cols = np.concatenate([edges[:, 1], edges[:, 0], np.arange(n)])
    a = sp.csr_matrix((np.ones(len(rows), np.float32), (rows, cols)), shape=(n, n))
    a.data[:] = 1.0  # duplicates were summed
    deg = np.asarray(a.sum(1)).ravel()
    return sp.diags((1.0 / deg).astype(np.float32)) @ a


def aggregate_sparse(h0, edges, layers=2):
    m = normalized_adjacency(len(h0), edges)
    out = [h0]
    for _ in range(layers):
        out.append(m @ out[-1])
    return out


def aggregate_dense(h0, edges, layers=2):
    n = len(h0)
    a = np.eye(n, dtype=np.float32)
    a[edges[:, 0], edges[:, 1]] = 1.0
    a[edges[:, 1], edges[:, 0]] = 1.0
    a /= a.sum(1, keepdims=True)
    out = [h0]
    for _ in range(layers):
        out.append(a @ out[-1])
    return out


def contract(n, edges, weights):
    """The graph robohop's planner searches (issue 28): each component of the
    0-weight (inter-image, cross-session) edges one vertex, the unit
    (intra-image) edges between two components one edge, deduplicated.
    Returns (labels per node, number of components, unique pairs a < b)."""
    zero = edges[weights == 0]
    a0 = sp.coo_matrix((np.ones(len(zero), np.int8), (zero[:, 0], zero[:, 1])), shape=(n, n))
    count, labels = csgraph.connected_components(a0, directed=False)
    unit = edges[weights != 0]
    a, b = labels[unit[:, 0]], labels[unit[:, 1]]
    keep = a != b
    lo, hi = np.minimum(a[keep], b[keep]).astype(np.int64), np.maximum(a[keep], b[keep]).astype(np.int64)
    pairs = np.unique(lo * count + hi)
    return labels, count, np.stack([pairs // count, pairs % count], 1)


def contracted_csr(count, pairs):
    """Symmetric scipy CSR of the contracted graph, unit weights."""
    rows = np.concatenate([pairs[:, 0], pairs[:, 1]])
    cols = np.concatenate([pairs[:, 1], pairs[:, 0]])
    return sp.csr_matrix((np.ones(len(rows), np.float64), (rows, cols)), shape=(count, count))


def bfs_path_scipy(csr, s, t):
    """Single pair by scipy's BFS (breadth_first_order with predecessors):
    the component path s ... t, or None."""
    _, pred = csgraph.breadth_first_order(csr, s, directed=True, return_predecessors=True)
    if s != t and pred[t] < 0:
        return None
    path = [t]
    while path[-1] != s:
        path.append(int(pred[path[-1]]))
    return path[::-1]


def distance_summary(per_node, source):
    """reached / sum / max / source of per-node distances (inf unreachable),
    the keys robohop bench reports."""
    finite = np.isfinite(per_node)
    values = per_node[finite]
    return {"reached": int(finite.sum()), "sum": int(values.sum()), "max": int(values.max()),
            "source": int(per_node[source]) if finite[source] else -1}


def contracted_ops(record_op, measure_args, n, edges, weights, source, target, goals):
    """Plan and distances-to-goal by igraph's and scipy's BFS on the
    contracted graph, with their setup (contraction, graph build) timed
    apart. Times are of the searches on the contracted graph alone: mapping
    nodes to components and the distances back to nodes are left out (robohop
    does both inside its calls)."""
    min_seconds = measure_args

    def measure(fn, seconds):  # both clocks; the CPU time recorded as cpu_seconds
        wall, runs, result, med, first, cpu = measure_both(fn, seconds)
        last_cpu[0] = cpu
        return wall, runs, result, med, first
    last_cpu = [None]

    def record(name, *args, **kw):
        record_op(name, *args, cpu_seconds=last_cpu[0], **kw)
    s, r, (labels, count, pairs), med, first = measure(lambda: contract(n, edges, weights), min_seconds)
    record("contract_setup", s, r, med, first, method="scipy connected_components + numpy unique",
           components=int(count), unit_edges=int(len(pairs)))
    cs, ct = int(labels[source]), int(labels[target])
    goal_components = np.unique(labels[goals])
    s, r, csr, med, first = measure(lambda: contracted_csr(count, pairs), min_seconds)
    record("contracted_setup_scipy", s, r, med, first, method="scipy.sparse CSR (both directions)",
           entries=int(csr.nnz))
    s, r, path, med, first = measure(lambda: bfs_path_scipy(csr, cs, ct), min_seconds)
    record("contracted_plan_scipy", s, r, med, first, method="scipy.sparse.csgraph.breadth_first_order",
           cost=len(path) - 1 if path else -1, path_components=len(path) if path else 0)
    def dijkstra_path():
        dist, pred = csgraph.dijkstra(csr, directed=True, indices=cs, unweighted=True, return_predecessors=True)
        if not np.isfinite(dist[ct]):
            return None
        path = [ct]
        while path[-1] != cs:
            path.append(int(pred[path[-1]]))
        return path[::-1]
    s, r, path, med, first = measure(dijkstra_path, min_seconds)
    record("contracted_plan_scipy_dijkstra", s, r, med, first,
           method="scipy.sparse.csgraph.dijkstra(unweighted, predecessors)",
           cost=len(path) - 1 if path else -1, path_components=len(path) if path else 0)
    s, r, d, med, first = measure(lambda: csgraph.dijkstra(csr, directed=True, indices=goal_components,
                                                           unweighted=True, min_only=True), min_seconds)
    record("contracted_distances_scipy", s, r, med, first,
           method="scipy.sparse.csgraph.dijkstra(unweighted, min_only)", **distance_summary(d[labels], source))
    if igraph is None:
        return
    # igraph: the same vertices and edges. For the distances to the goal set
    # a second graph with one extra vertex joined to the goal components, so
    # that one BFS gives every distance to the set (igraph's Python
    # distances() runs one search per source), 1 subtracted after; the plan
    # searches the graph without it (through it two goal components would be
    # 2 apart).
    s, r, g, med, first = measure(lambda: igraph.Graph(n=int(count), edges=pairs.tolist()), min_seconds)
    record("contracted_setup_igraph", s, r, med, first, method="igraph.Graph", vertices=g.vcount(), edges=g.ecount())
    s, r, vpath, med, first = measure(lambda: g.get_shortest_paths(cs, to=ct, output="vpath")[0], min_seconds)
    record("contracted_plan_igraph", s, r, med, first, method="igraph get_shortest_paths (BFS)",
           cost=len(vpath) - 1 if vpath else -1, path_components=len(vpath))
    g = None
    hub = np.stack([np.full(len(goal_components), count), goal_components], 1)
    s, r, g, med, first = measure(lambda: igraph.Graph(n=int(count) + 1, edges=np.concatenate([pairs, hub]).tolist()),
                                  min_seconds)
    record("contracted_setup_igraph_goal_vertex", s, r, med, first,
           method="igraph.Graph + a vertex joined to the goal set", vertices=g.vcount(), edges=g.ecount())
    s, r, d, med, first = measure(lambda: g.distances(source=[int(count)], mode="all")[0], min_seconds)
    per_component = np.asarray(d[:count], np.float64) - 1
    record("contracted_distances_igraph", s, r, med, first,
           method="igraph distances from a vertex joined to the goal set", **distance_summary(per_component[labels], source))


def make_graph(n, edges, weights):
    g = nx.Graph()
    g.add_nodes_from(range(n))
    g.add_weighted_edges_from(zip(edges[:, 0].tolist(), edges[:, 1].tolist(), weights.tolist()))
    return g


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("npz", help="map exported by `robohop export MAP -o MAP.npz`")
    p.add_argument("--window", type=int, default=3, help="inter_window of the map's graph options")
    p.add_argument("--threshold", type=float, default=0.9, help="Eq. 1 theta")
    p.add_argument("--no-fallback", action="store_true")
    p.add_argument("--close-loop", action="store_true")
    p.add_argument("--min-seconds", type=float, default=0.5,
                   help="repeat fast operations until this long (median reported)")
    p.add_argument("--allpairs-budget", type=float, default=5.0,
                   help="seconds of single-source runs to time for the all-pairs extrapolation")
    p.add_argument("--shortest-path-max-nodes", type=int, default=150000,
                   help="also time nx.shortest_path up to this many nodes")
    p.add_argument("--dense-max-nodes", type=int, default=12000,
                   help="also time dense numpy aggregation up to this many nodes")
    p.add_argument("--no-contracted", action="store_true",
                   help="skip igraph's and scipy's BFS on the contracted graph")
    p.add_argument("--contracted-only", action="store_true",
                   help="only igraph's and scipy's BFS on the contracted graph (with their setup)")
    a = p.parse_args()

    ops = {}

    first = None

    def record(name, seconds, runs, median=None, first_run=None, cpu_seconds=None, **result):
        ops[name] = {"seconds": seconds, "median_seconds": seconds if median is None else median,
                     "first_seconds": first_run if first_run is not None else first if median is not None
                     else seconds, "runs": runs, "result": result}
        if cpu_seconds is not None:
            ops[name]["cpu_seconds"] = cpu_seconds

    t0 = time.perf_counter()
    with np.load(a.npz) as f:
        z = {k: f[k] for k in f.files}
    record("load_npz", time.perf_counter() - t0, 1)
    n = len(z["nodes_frame"])
    num_frames = len(z["frames_size"])
    offsets = frame_offsets(z["nodes_frame"], num_frames)
    edges = z["edges"].astype(np.int64)
    is_intra = z["edge_type"] == 0

    source, target = 0, int(offsets[num_frames] - 1)
    goals = list(range(int(offsets[num_frames - 1]), int(offsets[num_frames])))
    if not a.no_contracted:
        contracted_ops(record, a.min_seconds, n, edges, z["edge_weight"], source, target, np.asarray(goals))
    if a.contracted_only:
        print_result(a, z, n, num_frames, edges, ops)
        return

    s, r, (intra, inter), med, first = measure(lambda: build_edges(
        z, offsets, a.window, a.threshold, not a.no_fallback, a.close_loop), a.min_seconds)
    stored_inter = np.unique(edges[~is_intra], axis=0)
    stored_intra = np.unique(edges[is_intra], axis=0)
    record("build_edges", s, r, med, intra_edges=len(intra), inter_edges=len(inter),
           inter_match_stored=bool(len(inter) == len(stored_inter) and (inter == stored_inter).all()),
           intra_match_stored=bool(len(intra) == len(stored_intra) and
                                   (np.unique(intra, axis=0) == stored_intra).all()),
           intra_common_with_stored=int(len(np.intersect1d(
               intra[:, 0] * n + intra[:, 1], stored_intra[:, 0] * n + stored_intra[:, 1]))))

    h0 = z["descriptors"]
    s, r, h, med, first = measure(lambda: aggregate_sparse(h0, edges), a.min_seconds)
    record("aggregate_2_layers", s, r, med, method="scipy.sparse CSR", h2_sum=float(h[-1].sum(dtype=np.float64)))
    del h
    if n <= a.dense_max_nodes:
        s, r, h, med, first = measure(lambda: aggregate_dense(h0, edges), a.min_seconds)
        record("aggregate_2_layers_dense", s, r, med, method="numpy dense (A + I)",
               h2_sum=float(h[-1].sum(dtype=np.float64)))
        del h


    s, r, g, med, first = measure(lambda: make_graph(n, edges, z["edge_weight"]), a.min_seconds)
    record("graph_build", s, r, med, nodes=g.number_of_nodes(), edges=g.number_of_edges())

    # Single pair: Dijkstra stopping at the target. nx.astar_path without a
    # heuristic is exactly that, with parent pointers; nx.shortest_path (the
    # usual call) keeps a copy of the path to every settled node, which is
    # slower and needs O(N * path length) memory (tens of GB at 1M nodes), so
    # it is timed only up to --shortest-path-max-nodes, for reference.
    def plan(fn):
        path = fn(g, source, target, weight="weight")
        return path, nx.path_weight(g, path, weight="weight")

    s, r, (path, cost), med, first = measure(lambda: plan(nx.astar_path), a.min_seconds)
    record("plan", s, r, med, method="nx.astar_path (Dijkstra, no heuristic)", cost=int(cost),
           path_nodes=len(path))
    if n <= a.shortest_path_max_nodes:
        s, r, (path, cost), med, first = measure(lambda: plan(nx.shortest_path), a.min_seconds)
        record("plan_shortest_path", s, r, med, method="nx.shortest_path", cost=int(cost),
               path_nodes=len(path))

    s, r, dist, med, first = measure(
        lambda: nx.multi_source_dijkstra_path_length(g, goals, weight="weight"), a.min_seconds)
    values = np.fromiter(dist.values(), dtype=np.float64, count=len(dist))
    record("distances_to_goal", s, r, med, reached=len(dist), sum=int(values.sum()), max=int(values.max()),
           source=int(dist.get(source, -1)))
    del dist, values

    # All pairs, as the authors precompute for every map: n single-source
    # Dijkstras. Timed on k random sources within the budget, then
    # extrapolated linearly; the n x n result would not fit in memory here.
    times, k = [], 0
    rng = np.random.default_rng(0)
    sources = rng.permutation(n)
    while k < n and (sum(times) < a.allpairs_budget or k == 0):
        t0 = time.perf_counter()
        nx.single_source_dijkstra_path_length(g, int(sources[k]), weight="weight")
        times.append(time.perf_counter() - t0)
        k += 1
    total = sum(times) / k * n
    record("all_pairs_precompute", total, k, extrapolated=k < n, sources_timed=k,
           matrix_bytes_float32=4 * n * n)
    g = None  # free the graph before retrieval

    q0, q1 = int(offsets[(num_frames - 1) // 2]), int(offsets[(num_frames - 1) // 2 + 1])
    queries = np.ascontiguousarray(h0[q0:q1])
    s, r, hits, med, first = measure(lambda: (queries @ h0.T).argmax(1), a.min_seconds)
    record("retrieval", s, r, med, queries=len(queries), hits=hits.tolist())

    print_result(a, z, n, num_frames, edges, ops)


def print_result(a, z, n, num_frames, edges, ops):
    print(json.dumps({
        "map": a.npz, "nodes": n, "frames": num_frames, "edges": len(edges),
        "python": sys.version.split()[0], "numpy": np.__version__, "scipy": scipy.__version__,
        "networkx": nx.__version__, "igraph": igraph.__version__ if igraph else None, "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
        "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
        "operations": ops}))


if __name__ == "__main__":
    main()
