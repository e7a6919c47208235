// Relational object queries (RoboHop, "Querying the Map with Open
// Vocabulary", target object search: "the closest X to Y"): candidates of the
// target and of the reference by CLIP similarity, then the pair joined by the
// shortest segment-level path. Also a small rule-based English parser of such
// sentences (an LLM parser lives in `llm`).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/core/matrix.h"
#include "robohop/planning/planner.h"
#include "robohop/queries/text_query.h"

namespace robohop {

struct RelationalQuery {
  std::string target;     // what to find, e.g. "available seat"
  std::string reference;  // what it must be close to, e.g. "coffee shop"
  bool operator==(const RelationalQuery&) const = default;
};

struct RelationalResult {
  std::vector<NodeScore> target_candidates;     // RankNodes(target), best first
  std::vector<NodeScore> reference_candidates;  // RankNodes(reference), best first
  NodeId target;      // chosen target node (invalid when !found)
  NodeId reference;   // the reference node the path ends at (invalid when !found)
  int path_cost = 0;  // intra-image hops from target to reference
  std::vector<NodeId> path;  // target ... reference
  bool found = false;
};

// Takes the top_k nodes for each embedding (RankNodes) and, for each target
// candidate t in score order, plans from t to the reference candidates other
// than t (a node is never its own reference). The chosen target is the one
// with the cheapest path; ties go to the higher-scoring target (the earlier
// candidate), and the reference is the one Planner::Plan reaches first.
// found is false when no target candidate reaches any reference candidate.
// Nodes with (*exclude)[i] true (e.g. flagged stuff) are candidates for
// neither. `planner` must have been built on `map`. Throws robohop::Error as
// RankNodes does, or when top_k < 1. O(top_k * (N + E)) plus the ranking.
RelationalResult SelectRelational(const TopologicalMap& map, const Planner& planner,
                                  const Vector& target_embedding,
                                  const Vector& reference_embedding, int top_k = 3,
                                  const std::vector<bool>* exclude = nullptr,
                                  const localization::RetrievalIndex* clip_index = nullptr);

// Parses a relational request in common English phrasing into target and
// reference noun phrases (lower-case, leading verbs/articles and trailing
// punctuation stripped). Recognized:
//   superlatives  "the closest X to Y", "nearest X to the Y", "closest X near Y"
//   relations     "X next to Y", "X near (to) Y", "X beside Y", "X by Y",
//                 "X close(st)/nearest to Y", "X adjacent to Y",
//                 "X in front of Y", "X behind Y", "X on (top of) Y",
//                 "X under/beneath/below/above Y", "X across from Y",
//                 "X opposite (to) Y"
//   leading verbs "find (me)", "locate", "go to", "take me to", "show me",
//                 "where is/are", "navigate to", "look for", "search for",
//                 "get me to", "bring me to", "i want/need (to go to)", "please"
//   fillers       "X that is / which is / that's next to Y"
// Every relation is treated as proximity by SelectRelational (the map has no
// metric geometry to tell "behind" from "in front of"); "on" is accepted since
// an object on another is adjacent to it in the image. "at", "with", "in" and
// "to" alone are not relations. Returns nullopt when no relation is found or
// either side is empty ("sofa", "go to the kitchen", "next to the door").
std::optional<RelationalQuery> ParseRelational(const std::string& sentence);

}  // namespace robohop
