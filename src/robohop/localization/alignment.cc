#include "robohop/localization/alignment.h"

#include <algorithm>
#include <cmath>

namespace robohop {

double NormalizedOffset(const TopologicalMap& map, NodeId node) {
  const Node& n = map.nodes[node.value];
  const double half = std::max(1, map.frames[n.frame.value].width) / 2.0;
  return (n.x - half) / half;
}

std::vector<MutualMatch> MutualBestMatches(const Matrix& sims, float threshold) {
  std::vector<MutualMatch> out;
  if (sims.rows() == 0 || sims.cols() == 0) return out;
  for (Eigen::Index q = 0; q < sims.rows(); ++q) {
    Eigen::Index n = 0, back = 0;
    const float s = sims.row(q).maxCoeff(&n);
    if (s < threshold) continue;
    sims.col(n).maxCoeff(&back);
    if (back != q) continue;
    out.push_back({q, n, s});
  }
  return out;
}

void ExcludeNodes(Matrix& sims, bool rows, std::uint32_t first, const std::vector<bool>* exclude) {
  if (!exclude) return;
  for (Eigen::Index i = 0; i < (rows ? sims.rows() : sims.cols()); ++i) {
    const std::size_t node = first + static_cast<std::size_t>(i);
    if (node >= exclude->size() || !(*exclude)[node]) continue;
    if (rows) sims.row(i).setConstant(-2.f);
    else sims.col(i).setConstant(-2.f);
  }
}

FrameAlignment ShiftConsensus(const std::vector<double>& shifts, double tolerance,
                              std::vector<std::size_t>* agreeing) {
  FrameAlignment out;
  std::size_t winner = 0;
  for (std::size_t c = 0; c < shifts.size(); ++c) {
    int agree = 0;
    double sum = 0;
    for (double x : shifts)
      if (std::abs(x - shifts[c]) <= tolerance) {
        ++agree;
        sum += x;
      }
    if (agree > out.matches) {
      out.matches = agree;
      out.shift = sum / agree;
      winner = c;
    }
  }
  if (agreeing) {
    agreeing->clear();
    if (out.matches > 0)
      for (std::size_t i = 0; i < shifts.size(); ++i)
        if (std::abs(shifts[i] - shifts[winner]) <= tolerance) agreeing->push_back(i);
  }
  return out;
}

std::vector<NodePairMatch> MatchFrameNodes(const TopologicalMap& map, const Matrix& node_descriptors, FrameId from,
                                           FrameId to, float threshold, const std::vector<bool>* exclude) {
  std::vector<NodePairMatch> out;
  if (from.value >= map.NumFrames() || to.value >= map.NumFrames()) return out;
  const auto [first_from, last_from] = map.FrameNodes(from);
  const auto [first, last] = map.FrameNodes(to);
  if (last.value <= first.value || last_from.value <= first_from.value) return out;
  // Rows: the nodes of `to` (where the content lies), columns: `from`.
  Matrix sims = node_descriptors.middleRows(first.value, last.value - first.value) *
                node_descriptors.middleRows(first_from.value, last_from.value - first_from.value).transpose();
  ExcludeNodes(sims, /*rows=*/true, first.value, exclude);
  ExcludeNodes(sims, /*rows=*/false, first_from.value, exclude);
  for (const MutualMatch& m : MutualBestMatches(sims, threshold)) {
    const NodeId t(first.value + static_cast<std::uint32_t>(m.row));
    const NodeId f(first_from.value + static_cast<std::uint32_t>(m.col));
    out.push_back({f, t, m.similarity, NormalizedOffset(map, t) - NormalizedOffset(map, f)});
  }
  return out;
}

FrameAlignment AlignFrames(const TopologicalMap& map, const Matrix& node_descriptors, FrameId from, FrameId to,
                           float threshold, double tolerance, const std::vector<bool>* exclude) {
  std::vector<double> shifts;
  for (const NodePairMatch& m : MatchFrameNodes(map, node_descriptors, from, to, threshold, exclude))
    shifts.push_back(m.shift);
  return ShiftConsensus(shifts, tolerance);
}

}  // namespace robohop
