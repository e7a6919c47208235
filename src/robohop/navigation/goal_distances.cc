#include "robohop/navigation/goal_distances.h"

#include <algorithm>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"

namespace robohop::navigation {

GoalDistances::GoalDistances(const Planner& planner, const std::vector<NodeId>& goals)
    : GoalDistances(
          planner.DistanceFieldTo((Require(!goals.empty(), "navigation: the goal node set is empty"), goals)),
          goals) {}

GoalDistances::GoalDistances(Planner::DistanceField field, const std::vector<NodeId>& goals)
    : GoalDistances(std::move(field.hops), goals, std::move(field.track_steps)) {}

GoalDistances::GoalDistances(std::vector<int> lengths, const std::vector<NodeId>& goals,
                             std::vector<int> track_steps)
    : lengths_(std::move(lengths)), track_steps_(std::move(track_steps)) {
  Require(track_steps_.empty() || track_steps_.size() == lengths_.size(),
          "navigation: track steps size != path lengths size");
  if (!goals.empty()) {
    is_goal_.assign(lengths_.size(), false);
    for (NodeId g : goals) {
      Require(g.value < lengths_.size(), "navigation: goal node out of range");
      is_goal_[g.value] = true;
    }
  }
  for (int l : lengths_)
    if (l != Planner::kUnreachable) max_finite_ = std::max(max_finite_, l);
}

double GoalDistances::Normalized(NodeId node) const {
  const int l = lengths_[node.value];
  if (l == Planner::kUnreachable) return 1.0;
  return max_finite_ == 0 ? 0.0 : static_cast<double>(l) / max_finite_;
}

std::vector<bool> FlagLargeSegments(const TopologicalMap& map, double max_area_fraction,
                                    double max_width_fraction) {
  std::vector<bool> flags(map.NumNodes(), false);
  for (std::size_t i = 0; i < map.NumNodes(); ++i) {
    const Frame& f = map.frames[map.nodes[i].frame.value];
    const Segment& s = map.segments[i];
    const double area = static_cast<double>(s.area) / std::max(1, f.width * f.height);
    const double width = static_cast<double>(s.bbox.width) / std::max(1, f.width);
    flags[i] = area > max_area_fraction || width > max_width_fraction;
  }
  return flags;
}

TopologicalMap PlanningGraphWithout(const TopologicalMap& map, const std::vector<bool>& flags,
                                    bool retriangulate) {
  Require(flags.size() == map.NumNodes(), "navigation: stuff flags size != map nodes");
  TopologicalMap g;
  g.frames = map.frames;
  g.nodes = map.nodes;
  // Retriangulated: the intra edges the frames would have had without the flagged nodes.
  if (retriangulate) g.edges = BuildIntraEdges(map, IntraMode::kDelaunay, FrameId(0), &flags);
  g.edges.reserve(g.edges.size() + map.edges.size());
  for (const Edge& e : map.edges) {
    if (flags[e.source.value] || flags[e.target.value]) continue;
    if (retriangulate && e.type == EdgeType::kIntra) continue;
    g.edges.push_back(e);
  }
  return g;
}

}  // namespace robohop::navigation
