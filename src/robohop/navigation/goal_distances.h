// Path lengths to the goal for navigation: one search from the
// goal node set per episode (Planner::DistanceFieldTo: inter-image edges
// cost 0 and intra-image hops 1), never an all-pairs matrix. A node on the
// goal's segment track has length 0. Beside the hops, each node's track
// steps (inter-image edges left on its fewest-hop path) measure progress
// along a segment track, where the hop count stays flat.
#pragma once

#include <vector>

#include "robohop/core/ids.h"
#include "robohop/core/map.h"
#include "robohop/planning/planner.h"

namespace robohop::navigation {

class GoalDistances {
 public:
  // Runs one search from `goals` on `planner`'s graph. Throws robohop::Error
  // when `goals` is empty or holds an id out of range.
  GoalDistances(const Planner& planner, const std::vector<NodeId>& goals);
  // From precomputed lengths (Planner::kUnreachable where none), e.g. tests;
  // track steps empty = all 0. Throws when the sizes differ.
  explicit GoalDistances(std::vector<int> lengths, const std::vector<NodeId>& goals = {},
                         std::vector<int> track_steps = {});

  // Hops from `node` to the nearest goal node, Planner::kUnreachable if none.
  int At(NodeId node) const { return lengths_[node.value]; }
  // True for the nodes of the goal set itself (not just length 0).
  bool IsGoal(NodeId node) const { return !is_goal_.empty() && is_goal_[node.value]; }
  // The same, one flag per node (empty when no goal set was given).
  const std::vector<bool>& goal_flags() const { return is_goal_; }
  // Inter-image edges left on the fewest-hop path (0 with no steps given).
  int TrackSteps(NodeId node) const { return track_steps_.empty() ? 0 : track_steps_[node.value]; }
  bool Reachable(NodeId node) const { return lengths_[node.value] != Planner::kUnreachable; }
  // Largest finite length over the map (0 when only goals are reachable).
  int MaxFinite() const { return max_finite_; }
  // At(node) / MaxFinite() in [0, 1] (0 when MaxFinite() is 0); 1 when
  // unreachable.
  double Normalized(NodeId node) const;
  std::size_t size() const { return lengths_.size(); }
  const std::vector<int>& lengths() const { return lengths_; }

 private:
  GoalDistances(Planner::DistanceField field, const std::vector<NodeId>& goals);

  std::vector<int> lengths_;
  std::vector<int> track_steps_;
  std::vector<bool> is_goal_;
  int max_finite_ = 0;
};

// "Stuff" without a semantic model: segments so large or so wide that they
// are floor, ceiling or walls seen across many frames. Their segment tracks
// join everything at zero cost and flatten the path lengths, so navigation
// plans without them (the paper removes stuff with CLIP). flags[i] is true
// when node i covers more than `max_area_fraction` of its image or its box
// is wider than `max_width_fraction` of it.
std::vector<bool> FlagLargeSegments(const TopologicalMap& map, double max_area_fraction,
                                    double max_width_fraction);

// The map's frames and nodes (no masks, descriptors or CLIP vectors) with
// the edges touching a flagged node dropped: a planning graph where flagged
// nodes are isolated (so unreachable from the goal, unless they are goals).
// Node ids are unchanged. With `retriangulate`, the intra-image edges are
// instead the Delaunay triangulation of each frame's unflagged nodes (the
// graph the frame would have had if the flagged segments had been removed
// before it was built, as the paper removes stuff), so that an object whose
// map neighbours were all stuff stays joined to the objects beside it.
// Throws robohop::Error when flags' size differs from the node count.
TopologicalMap PlanningGraphWithout(const TopologicalMap& map, const std::vector<bool>& flags,
                                    bool retriangulate = false);

}  // namespace robohop::navigation
