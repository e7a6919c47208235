// One-frame localization for starting a navigation episode (RoboHop Sec.
// III-C): every observed segment votes for the map frame of its best node
// above a threshold; and the plan from that frame to the goal set.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "robohop/core/map.h"
#include "robohop/localization/alignment.h"
#include "robohop/navigation/observation.h"
#include "robohop/planning/planner.h"

namespace robohop::navigation {

// The voted map frame (ties: larger similarity sum), none when no segment
// matches above `threshold`. `node_descriptors`: NumNodes rows, normalized.
std::optional<FrameId> LocalizeFrame(const TopologicalMap& map, const Matrix& node_descriptors,
                                     const Observation& observation, float threshold);

// Frames joined by at least one inter-image edge, per frame (sorted, no
// self-links): the map's sequence as a graph, so "near" also holds across a
// closed loop or a revisit. O(E + F log F).
std::vector<std::vector<std::uint32_t>> FrameNeighbours(const TopologicalMap& map);
// Per frame, its hop distance from `frame` in that graph when at most
// `max_hops`, else -1. O(frames + links).
std::vector<int> FrameHopsFrom(const std::vector<std::vector<std::uint32_t>>& neighbours, FrameId frame,
                               int max_hops);

// Where `frame`'s content lies in the observation: over the mutual best
// matches between the observed segments and the frame's nodes (each the
// other's best, similarity >= threshold), the horizontal shift (observed
// offset - node offset, offsets in units of half the image width as
// NormalizedOffset) that most matches agree on within `tolerance` (1-D
// consensus, O(m^2) for m matches), averaged over those. A map node at
// offset x is then expected at x + shift, matched or not. For a rotation
// about the camera (or a small translation) the true matches agree and false
// ones scatter, so `matches` (the consensus size) is the evidence. Nodes
// flagged in `exclude` (one flag per map node; e.g. NavigationMap::stuff())
// take no part: floor, ceiling and walls look alike and sit at the same
// place in every view, so their matches agree on no shift at all.
// FrameAlignment, kAlignTolerance and AlignFrames (the same between two map
// frames: where the content of `from` lies in `to`) live in
// localization/alignment.h (sessions/ verifies frame pairs with them).
using robohop::AlignFrames;
using robohop::FrameAlignment;
using robohop::kAlignTolerance;
FrameAlignment AlignFrame(const TopologicalMap& map, const Matrix& node_descriptors,
                          const Observation& observation, FrameId frame, float threshold,
                          double tolerance = kAlignTolerance, const std::vector<bool>* exclude = nullptr);

// The goal's views: the goal nodes, and the nodes joined to a view through
// an inter-image edge that the two frames' alignment confirms. The goal's
// point is carried along (its offset in the view's frame plus the frames'
// shift, AlignFrames resting on at least `min_matches`), and a neighbour
// within `tolerance` of it is a view too; nodes in `exclude` take no part.
// A segment track verified by geometry: a false Eq. 1 edge joins segments
// the frames' shift does not carry onto each other, so the chain stops
// there, and comparing with the carried point, not the last view's
// centroid, keeps it from drifting onto a neighbour. Goals first, then in
// breadth-first order; O(E + aligned frame pairs x their nodes^2), once
// per goal.
struct GoalView {
  NodeId node;
  double offset = 0;  // where the goal lies in the node's frame (half widths, as NormalizedOffset)
};
std::vector<GoalView> GoalViews(const TopologicalMap& map, const Matrix& node_descriptors,
                                const std::vector<NodeId>& goals, float threshold, int min_matches,
                                double tolerance = kAlignTolerance, const std::vector<bool>* exclude = nullptr);

// Where the goal lies in the observation (offset in half widths, as
// NormalizedOffset): of `views`' frames, the one AlignFrame aligns on the
// most matches (at least `min_matches`; ties: the earlier view) places the
// goal at that view's offset plus the shift. With `frame_hops` (one entry
// per frame, FrameHopsFrom), only frames with an entry >= 0 take part (an
// empty vector: none). Each frame is aligned once. None when no frame
// aligns well enough.
std::optional<double> PlaceGoal(const TopologicalMap& map, const Matrix& node_descriptors,
                                const Observation& observation, const std::vector<GoalView>& views, float threshold,
                                int min_matches, const std::vector<bool>* exclude = nullptr,
                                const std::vector<int>* frame_hops = nullptr);

// Plan from all nodes of `frame` to `goals`; empty when unreachable.
std::vector<NodeId> PlanFromFrame(const Planner& planner, FrameId frame,
                                  const std::vector<NodeId>& goals);

// A plan ends at the first goal node its search reaches: along a segment
// track (inter-image edges, cost 0) that is the goal object's earliest,
// usually farthest and smallest, view. This is the goal node on the same
// track as `node` (joined to it through inter-image edges of `graph` whose
// ends are both goals) that covers the largest fraction of its image (ties:
// the later frame): the closest view of the goal the map holds, which a
// controller arriving by area (discrete: done_area_ratio) should compare
// with. `node` itself when it is not a goal or has no such neighbour.
// `is_goal`: one flag per node. O(N + E).
NodeId ClosestGoalView(const TopologicalMap& map, const TopologicalMap& graph, const std::vector<bool>& is_goal,
                       NodeId node);

// LocalizeFrame, then PlanFromFrame: the plan a discrete controller starts
// with; empty when the observation localizes nowhere or the goals are
// unreachable from its frame.
std::vector<NodeId> PlanFromObservation(const TopologicalMap& map, const Matrix& node_descriptors,
                                        const Planner& planner, const Observation& observation,
                                        float threshold, const std::vector<NodeId>& goals);

}  // namespace robohop::navigation
