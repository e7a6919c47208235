#include "robohop/queries/relational.h"

#include <algorithm>
#include <string>

#include "robohop/core/error.h"

namespace robohop {

RelationalResult SelectRelational(const TopologicalMap& map, const Planner& planner,
                                  const Vector& target_embedding,
                                  const Vector& reference_embedding, int top_k,
                                  const std::vector<bool>* exclude,
                                  const localization::RetrievalIndex* clip_index) {
  Require(top_k >= 1, "top_k must be >= 1 (got " + std::to_string(top_k) + ")");
  RelationalResult result;
  result.target_candidates = RankNodes(map, target_embedding, top_k, exclude, clip_index);
  result.reference_candidates = RankNodes(map, reference_embedding, top_k, exclude, clip_index);

  for (const NodeScore& t : result.target_candidates) {
    std::vector<NodeId> refs;
    for (const NodeScore& r : result.reference_candidates)
      if (r.node != t.node) refs.push_back(r.node);
    if (refs.empty()) continue;
    PlanResult plan = planner.Plan({t.node}, refs);
    if (plan.status != PlanResult::Status::kFound) continue;
    // Strictly cheaper only: candidates come best score first, so ties keep
    // the higher-scoring target.
    if (result.found && plan.cost >= result.path_cost) continue;
    result.found = true;
    result.target = t.node;
    result.reference = plan.nodes.back();
    result.path_cost = plan.cost;
    result.path = std::move(plan.nodes);
  }
  return result;
}

}  // namespace robohop
