#include "robohop/navigation/localize_frame.h"

#include "robohop/localization/localizer.h"
#include "robohop/localization/retrieval.h"

namespace robohop::nav {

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

std::vector<NodeId> PlanFromFrame(const Planner& planner, FrameId frame, const std::vector<NodeId>& goals) {
  const PlanResult plan = planner.Plan(planner.NodesOfFrame(frame), goals);
  return plan.status == PlanResult::Status::kFound ? plan.nodes : std::vector<NodeId>{};
}

std::vector<NodeId> PlanFromObservation(const TopologicalMap& map, const Matrix& node_descriptors,
                                        const Planner& planner, const Observation& observation,
                                        float threshold, const std::vector<NodeId>& goals) {
  const std::optional<FrameId> frame = LocalizeFrame(map, node_descriptors, observation, threshold);
  return frame ? PlanFromFrame(planner, *frame, goals) : std::vector<NodeId>{};
}

}  // namespace robohop::nav
