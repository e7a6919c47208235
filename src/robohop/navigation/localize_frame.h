// One-frame localization for starting a navigation episode (RoboHop Sec.
// III-C): every observed segment votes for the map frame of its best node
// above a threshold; and the plan from that frame to the goal set.
#pragma once

#include <optional>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/navigation/observation.h"
#include "robohop/planning/planner.h"

namespace robohop::nav {

// The voted map frame (ties: larger similarity sum), none when no segment
// matches above `threshold`. `node_descriptors`: NumNodes rows, normalized.
std::optional<FrameId> LocalizeFrame(const TopologicalMap& map, const Matrix& node_descriptors,
                                     const Observation& observation, float threshold);

// Plan from all nodes of `frame` to `goals`; empty when unreachable.
std::vector<NodeId> PlanFromFrame(const Planner& planner, FrameId frame,
                                  const std::vector<NodeId>& goals);

// LocalizeFrame, then PlanFromFrame: the plan a discrete controller starts
// with; empty when the observation localizes nowhere or the goals are
// unreachable from its frame.
std::vector<NodeId> PlanFromObservation(const TopologicalMap& map, const Matrix& node_descriptors,
                                        const Planner& planner, const Observation& observation,
                                        float threshold, const std::vector<NodeId>& goals);

}  // namespace robohop::nav
