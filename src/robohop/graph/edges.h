// Intra- and inter-image edge construction (RoboHop Sec. III-A, Eq. 1).
#pragma once

#include <utility>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/graph/graph_options.h"

namespace robohop {

// Undirected Delaunay edges (i < j, local indices) of 2-D points. Three or
// fewer points: the complete graph. Duplicate or collinear points handled
// (collinear points are joined as a chain). O(n log n).
std::vector<std::pair<int, int>> DelaunayEdges(const std::vector<float>& xs,
                                               const std::vector<float>& ys);

// Intra-image edges of every frame in [first_frame, map.frames.size()).
// kComplete materializes all pairs: use it for small maps and for export;
// the planner's Intra-All mode never needs it.
std::vector<Edge> BuildIntraEdges(const TopologicalMap& map, IntraMode mode,
                                  FrameId first_frame = FrameId(0));

// Inter-image edges by Eq. 1 for every pair (t, t') with t'-t in
// [1, inter_window] and t' >= first_frame (so appending frames only computes
// the pairs that involve new frames), plus the fallback edge and the closing
// edges when enabled. Uses map.descriptors (l2-normalized rows).
// Each (i in t) -> argmax_j s_ij in t' above theta gives one edge; duplicates
// merged. O(sum over pairs of k_t * k_t' * D) via GEMM.
std::vector<Edge> BuildInterEdges(const TopologicalMap& map, const GraphOptions& options,
                                  FrameId first_frame = FrameId(0));

// Inter edges between two node sets given their descriptors (rows), with
// Eq. 1 from a to b, node ids offset by a_first / b_first. Adds the single
// best pair when `fallback` and no pair passes theta. Exposed for tests.
std::vector<Edge> AssociateFrames(const Matrix& a, NodeId a_first, const Matrix& b,
                                  NodeId b_first, float threshold, bool fallback,
                                  bool associate_all);

}  // namespace robohop
