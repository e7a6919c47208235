// Two views of one place aligned by their segment matches (issue 26 moved
// this down from navigation/, which keeps calling it, so that sessions/ can
// verify a frame pair of two traversals the same way): the mutual best
// matches between the two frames' segments (each the other's best above a
// threshold), and the horizontal shift most of them agree on. For a rotation
// about the camera (or a small translation) the true matches agree and false
// ones scatter, so the consensus size is the evidence.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/core/matrix.h"

namespace robohop {

// A map node's centroid offset from its frame's centre, in units of half the
// frame width: -1 at the left edge, +1 at the right edge.
double NormalizedOffset(const TopologicalMap& map, NodeId node);

inline constexpr double kAlignTolerance = 0.1;  // half widths, the default consensus window
struct FrameAlignment {
  double shift = 0;  // half widths
  int matches = 0;   // mutual best matches that agree on it
};

// The mutual best matches of a similarity matrix: (row, column) where the
// row's best column (ties: the lower index) has the row as its best (ties:
// the lower index) and the similarity is >= threshold. Sorted by row.
// O(rows x cols).
struct MutualMatch {
  Eigen::Index row = 0, col = 0;
  float similarity = 0.f;
};
std::vector<MutualMatch> MutualBestMatches(const Matrix& sims, float threshold);

// Rules out the rows (or columns) of `sims` whose nodes (row / column i is
// node first + i) are flagged in `exclude` (one flag per map node; null:
// none): they get similarity -2, below any threshold.
void ExcludeNodes(Matrix& sims, bool rows, std::uint32_t first, const std::vector<bool>* exclude);

// The shift most of `shifts` agree on within `tolerance` (1-D consensus:
// each shift a candidate, the first with the most shifts within tolerance
// wins), averaged over them; `agreeing`, when given, gets their indices
// (ascending). O(m^2).
FrameAlignment ShiftConsensus(const std::vector<double>& shifts, double tolerance,
                              std::vector<std::size_t>* agreeing = nullptr);

// The mutual best matches between the nodes of two map frames, by
// `node_descriptors` (NumNodes rows, normalized), at >= threshold; nodes
// flagged in `exclude` take no part. Each with its shift: offset in `to` -
// offset in `from` (NormalizedOffset). Sorted by the `to` node.
struct NodePairMatch {
  NodeId from, to;
  float similarity = 0.f;
  double shift = 0;  // half widths
};
std::vector<NodePairMatch> MatchFrameNodes(const TopologicalMap& map, const Matrix& node_descriptors, FrameId from,
                                           FrameId to, float threshold, const std::vector<bool>* exclude = nullptr);

// Where the content of `from` lies in `to`: ShiftConsensus of
// MatchFrameNodes' shifts. Nothing (0 matches) for a frame out of range or
// without nodes.
FrameAlignment AlignFrames(const TopologicalMap& map, const Matrix& node_descriptors, FrameId from, FrameId to,
                           float threshold, double tolerance = kAlignTolerance,
                           const std::vector<bool>* exclude = nullptr);

}  // namespace robohop
