// The JSON of the results every front end reports (the CLI's --json,
// Python's to_json, ROS status messages, the viewer's API): one writer per
// typed result, so that all of them report the same fields.
#pragma once

#include <nlohmann/json.hpp>

#include "robohop/core/map.h"
#include "robohop/localization/localizer.h"
#include "robohop/navigation/navigator.h"
#include "robohop/planning/planner.h"

namespace robohop::report {

using Json = nlohmann::json;

// {"mode", "status": "found"|"unreachable", "cost", "hops", "nodes": [{node,
// frame, segment, x, y}], "edges": [{source, target, type, weight}],
// "tracks": [{first_step, last_step, first_frame, last_frame}]}.
Json PlanJson(const TopologicalMap& map, const PlanResult& plan, PlanMode mode);

// {"path", "frame" (null when not localized), "votes", "segments",
// "matches": [{segment, node, frame, similarity}]}.
Json LocalizationJson(const QueryLocalization& localization);

// {"step", "state", "reason", "v", "omega", "matches" (count),
// "path_length" (-1 unknown), "localized_frame"?, "target_node"?,
// "plan_step"? (discrete)}.
Json NavigationStepJson(const nav::NavigationStep& step);

}  // namespace robohop::report
