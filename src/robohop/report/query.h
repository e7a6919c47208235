// The JSON of a query's answer (queries/answer.h), written in one place for
// `robohop query --json`, the viewer's /api/query and Python's
// QueryAnswer.to_dict().
#pragma once

#include <nlohmann/json.hpp>

#include "robohop/core/map.h"
#include "robohop/queries/answer.h"

namespace robohop::report {

// One node of a ranking: {"node", "frame", "segment", "score", "x", "y",
// "bbox": [x, y, w, h], "area", "image" (the frame's source path)}.
nlohmann::json QueryNodeJson(const TopologicalMap& map, NodeId node, float score);

// {"map", "query", "clip_model", "warning"? (only when there is one),
// "kind": "text"|"relational", then
//   text:       "results": [QueryNodeJson + "rank" (1 = best)]
//   relational: "parser": "built-in"|"llm", "target", "reference",
//               "target_candidates", "reference_candidates" (as "results"),
//               "found", and when found "chosen": {"target", "reference"}
//               (QueryNodeJson without "score"), "path_cost", "path": [node ids]}.
// `map` must be the map the answer was computed on.
nlohmann::json QueryJson(const TopologicalMap& map, const QueryAnswer& answer);

}  // namespace robohop::report
