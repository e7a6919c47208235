// Intra- and inter-image edge construction (RoboHop Sec. III-A, Eq. 1).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/graph/graph_options.h"
#include "robohop/keypoints/keypoints.h"

namespace robohop {

// Undirected Delaunay edges (i < j, local indices, sorted) of 2-D points.
// Three or fewer points: the complete graph. Otherwise the Delaunay
// triangulation (Guibas-Stolfi divide and conquer, exact integer predicates
// on coordinates snapped to a 2^30 grid over the bounding box, so it never
// fails on degenerate input): co-circular points get one diagonal (a square
// has 5 edges); all-collinear points are joined as a chain in sorted order;
// duplicates (points equal after snapping) are merged, each extra copy
// getting one edge to its first twin so no point is isolated. Throws
// robohop::Error when xs and ys differ in size or a coordinate is not
// finite. O(n log n).
std::vector<std::pair<int, int>> DelaunayEdges(const std::vector<float>& xs,
                                               const std::vector<float>& ys);

// Intra-image edges of every frame in [first_frame, map.frames.size()).
// kComplete materializes all pairs: use it for small maps and for export;
// the planner's Intra-All mode never needs it.
// Nodes flagged in `without` (one flag per node, or null) take no part: the
// edges a frame would have had without them.
std::vector<Edge> BuildIntraEdges(const TopologicalMap& map, IntraMode mode,
                                  FrameId first_frame = FrameId(0), const std::vector<bool>* without = nullptr);

// Inter-image edges by Eq. 1 for every pair (t, t') with t'-t in
// [1, inter_window] and t' >= first_frame (so appending frames only computes
// the pairs that involve new frames), plus the fallback edge and the closing
// edges when enabled. Uses map.descriptors (l2-normalized rows).
// Each (i in t) -> argmax_j s_ij in t' above theta gives one edge; duplicates
// merged. O(sum over pairs of k_t * k_t' * D) via GEMM.
// Fallback (options.fallback_edge): a consecutive pair (t, t+1) with no Eq. 1
// edge keeps its single best pair (highest s_ij over all pairs).
// close_loop: with F frames, the sequence is treated as circular: for
// d in [1, inter_window] and t in [F-d, F-1], frame t is associated (t -> t')
// with t' = t + d - F, unless F - d <= inter_window (that frame pair is
// already a regular pair, so it is never associated twice). The fallback
// also applies to the (F-1, 0) pair. Closing pairs depend on which frames
// are last, so they are recomputed in full whenever first_frame < F (and
// not at all when first_frame == F); a caller appending frames to a
// close_loop map must first drop its old closing edges, i.e. the inter edges
// whose frames are more than inter_window apart.
// Association other than kDescriptor matches the two frames' keypoints
// (map.keypoints, matched and linked with `keypoints`, whose method must be
// the one they were detected with): kKeypoints gives an edge per
// keypoints::LinkSegments link, kEither adds those to the Eq. 1 edges,
// kBoth keeps the Eq. 1 edges whose segments are linked too. Keypoint edges
// carry the descriptor similarity h_i . h_j. The fallback edge is the
// best descriptor pair, as above.
// Output: canonical, sorted by (source, target), no duplicates.
// Throws robohop::Error on invalid options, descriptor rows != nodes,
// first_frame > F, or keypoint association on a map without keypoints.
std::vector<Edge> BuildInterEdges(const TopologicalMap& map, const GraphOptions& options,
                                  FrameId first_frame = FrameId(0),
                                  const keypoints::KeypointOptions& keypoints = {});

// Inter edges between two node sets given their descriptors (rows), with
// Eq. 1 from a to b, node ids offset by a_first / b_first. Adds the single
// best pair when `fallback` and no pair passes theta. Exposed for tests.
// Argmax ties go to the lowest index. Returns canonical, sorted edges; none
// when a set is empty. Throws robohop::Error when the column counts differ
// or the two id ranges overlap.
std::vector<Edge> AssociateFrames(const Matrix& a, NodeId a_first, const Matrix& b,
                                  NodeId b_first, float threshold, bool fallback,
                                  bool associate_all);

// Node id ranges per frame: the nodes of frame f are [offsets[f],
// offsets[f+1]); offsets.size() == map.NumFrames() + 1. O(N). Throws
// robohop::Error when nodes are not grouped by frame or name a missing frame.
std::vector<std::uint32_t> FrameOffsets(const TopologicalMap& map);

// Sorts edges by (source, target) and removes duplicates (same endpoints and
// type; the first after sorting by descending similarity is kept). Expects
// canonical edges (see MakeEdge). O(E log E).
void CanonicalizeEdges(std::vector<Edge>* edges);

}  // namespace robohop
