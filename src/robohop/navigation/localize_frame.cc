#include "robohop/navigation/localize_frame.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>
#include <utility>

#include "robohop/localization/localizer.h"
#include "robohop/localization/retrieval.h"

namespace robohop::navigation {

std::optional<FrameId> LocalizeFrame(const TopologicalMap& map, const Matrix& node_descriptors,
                                     const Observation& observation, float threshold) {
  const Matrix& rows = observation.MatchRows();
  if (rows.rows() == 0 || node_descriptors.rows() == 0) return std::nullopt;
  std::vector<NodeMatch> matches;
  const std::vector<RetrievalHit> hits = RetrieveBest(rows, node_descriptors);
  for (std::size_t q = 0; q < hits.size(); ++q) {
    if (hits[q].index < 0 || hits[q].similarity < threshold) continue;
    const NodeId node(static_cast<std::uint32_t>(hits[q].index));
    matches.push_back({static_cast<std::uint32_t>(q), node, map.nodes[node.value].frame, hits[q].similarity});
  }
  return VoteFrame(matches);
}

std::vector<std::vector<std::uint32_t>> FrameNeighbours(const TopologicalMap& map) {
  std::vector<std::vector<std::uint32_t>> out(map.NumFrames());
  for (const Edge& e : map.edges) {
    if (!JoinsImages(e.type)) continue;
    const std::uint32_t a = map.nodes[e.source.value].frame.value, b = map.nodes[e.target.value].frame.value;
    if (a == b) continue;
    out[a].push_back(b);
    out[b].push_back(a);
  }
  for (auto& v : out) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return out;
}

std::vector<int> FrameHopsFrom(const std::vector<std::vector<std::uint32_t>>& neighbours, FrameId frame,
                               int max_hops) {
  std::vector<int> hops(neighbours.size(), -1);
  if (frame.value >= neighbours.size() || max_hops < 0) return hops;
  std::vector<std::uint32_t> ring{frame.value};
  hops[frame.value] = 0;
  for (int h = 1; h <= max_hops && !ring.empty(); ++h) {
    std::vector<std::uint32_t> next;
    for (std::uint32_t f : ring)
      for (std::uint32_t g : neighbours[f])
        if (hops[g] < 0) {
          hops[g] = h;
          next.push_back(g);
        }
    ring = std::move(next);
  }
  return hops;
}

FrameAlignment AlignFrame(const TopologicalMap& map, const Matrix& node_descriptors,
                          const Observation& observation, FrameId frame, float threshold,
                          double tolerance, const std::vector<bool>* exclude) {
  const Matrix& rows = observation.MatchRows();
  if (rows.rows() == 0 || frame.value >= map.NumFrames()) return {};
  const auto [first, last] = map.FrameNodes(frame);
  if (last.value <= first.value) return {};
  Matrix sims = rows * node_descriptors.middleRows(first.value, last.value - first.value).transpose();
  ExcludeNodes(sims, /*rows=*/false, first.value, exclude);
  std::vector<double> shifts;
  for (const MutualMatch& m : MutualBestMatches(sims, threshold))
    shifts.push_back(NormalizedOffset(observation.segments[static_cast<std::size_t>(m.row)], observation.image_size) -
                     NormalizedOffset(map, NodeId(first.value + static_cast<std::uint32_t>(m.col))));
  return ShiftConsensus(shifts, tolerance);
}

std::vector<GoalView> GoalViews(const TopologicalMap& map, const Matrix& node_descriptors,
                                const std::vector<NodeId>& goals, float threshold, int min_matches, double tolerance,
                                const std::vector<bool>* exclude) {
  std::vector<std::vector<std::uint32_t>> next(map.NumNodes());
  auto excluded = [&](std::uint32_t n) { return exclude && n < exclude->size() && (*exclude)[n]; };
  for (const Edge& e : map.edges)
    if (JoinsImages(e.type) && e.source.value < map.NumNodes() && e.target.value < map.NumNodes() &&
        !excluded(e.source.value) && !excluded(e.target.value)) {
      next[e.source.value].push_back(e.target.value);
      next[e.target.value].push_back(e.source.value);
    }
  std::map<std::pair<std::uint32_t, std::uint32_t>, FrameAlignment> shifts;  // (from, to) frames
  std::vector<bool> seen(map.NumNodes(), false);
  std::vector<GoalView> views;
  for (NodeId g : goals)
    if (g.value < map.NumNodes() && !seen[g.value]) {
      seen[g.value] = true;
      views.push_back({g, NormalizedOffset(map, g)});
    }
  for (std::size_t head = 0; head < views.size(); ++head) {
    const GoalView u = views[head];
    const std::uint32_t fu = map.nodes[u.node.value].frame.value;
    for (std::uint32_t v : next[u.node.value]) {
      const std::uint32_t fv = map.nodes[v].frame.value;
      if (seen[v] || fv == fu) continue;
      auto it = shifts.find({fu, fv});
      if (it == shifts.end())
        it = shifts.emplace(std::make_pair(fu, fv),
                            AlignFrames(map, node_descriptors, FrameId(fu), FrameId(fv), threshold, tolerance,
                                        exclude))
                 .first;
      const FrameAlignment& a = it->second;
      const double expected = u.offset + a.shift;
      if (a.matches < min_matches || std::abs(NormalizedOffset(map, NodeId(v)) - expected) > tolerance) continue;
      seen[v] = true;
      views.push_back({NodeId(v), expected});
    }
  }
  return views;
}

std::optional<double> PlaceGoal(const TopologicalMap& map, const Matrix& node_descriptors,
                                const Observation& observation, const std::vector<GoalView>& views, float threshold,
                                int min_matches, const std::vector<bool>* exclude,
                                const std::vector<int>* frame_hops) {
  std::unordered_map<std::uint32_t, FrameAlignment> aligned;  // per frame
  std::optional<double> placed;
  int best = min_matches - 1;
  for (const GoalView& v : views) {
    const std::uint32_t f = map.nodes[v.node.value].frame.value;
    if (frame_hops && (f >= frame_hops->size() || (*frame_hops)[f] < 0)) continue;
    auto it = aligned.find(f);
    if (it == aligned.end())
      it = aligned.emplace(f, AlignFrame(map, node_descriptors, observation, FrameId(f), threshold,
                                         kAlignTolerance, exclude)).first;
    if (it->second.matches > best) {
      best = it->second.matches;
      placed = v.offset + it->second.shift;
    }
  }
  return placed;
}

std::vector<NodeId> PlanFromFrame(const Planner& planner, FrameId frame, const std::vector<NodeId>& goals) {
  const PlanResult plan = planner.Plan(planner.NodesOfFrame(frame), goals);
  return plan.status == PlanResult::Status::kFound ? plan.nodes : std::vector<NodeId>{};
}

NodeId ClosestGoalView(const TopologicalMap& map, const TopologicalMap& graph, const std::vector<bool>& is_goal,
                       NodeId node) {
  auto goal = [&](std::uint32_t n) { return n < is_goal.size() && is_goal[n] && n < map.NumNodes(); };
  if (!goal(node.value)) return node;
  std::vector<std::vector<std::uint32_t>> next(map.NumNodes());
  for (const Edge& e : graph.edges)
    if (JoinsImages(e.type) && goal(e.source.value) && goal(e.target.value)) {
      next[e.source.value].push_back(e.target.value);
      next[e.target.value].push_back(e.source.value);
    }
  auto area = [&](std::uint32_t n) {
    const Frame& f = map.frames[map.nodes[n].frame.value];
    return static_cast<double>(map.segments[n].area) / std::max(1, f.width * f.height);
  };
  std::vector<bool> seen(map.NumNodes(), false);
  std::vector<std::uint32_t> queue{node.value};
  seen[node.value] = true;
  std::uint32_t best = node.value;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t v = queue[head];
    const double a = area(v), b = area(best);
    if (a > b || (a == b && map.nodes[v].frame.value > map.nodes[best].frame.value)) best = v;
    for (std::uint32_t w : next[v])
      if (!seen[w]) {
        seen[w] = true;
        queue.push_back(w);
      }
  }
  return NodeId(best);
}

std::vector<NodeId> PlanFromObservation(const TopologicalMap& map, const Matrix& node_descriptors,
                                        const Planner& planner, const Observation& observation,
                                        float threshold, const std::vector<NodeId>& goals) {
  const std::optional<FrameId> frame = LocalizeFrame(map, node_descriptors, observation, threshold);
  return frame ? PlanFromFrame(planner, *frame, goals) : std::vector<NodeId>{};
}

}  // namespace robohop::navigation
