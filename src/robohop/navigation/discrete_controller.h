// Discrete ("hopping") navigation (RoboHop Sec. III-E): the robot follows a
// segment-level plan node by node. Each frame the current plan node's
// descriptor is matched against the observation's segments:
//  - best similarity under `match_threshold`: LOST, rotate in place towards
//    where the node was last seen, for at most `max_lost_steps` frames in a
//    row (then FAILED);
//  - else TRACK: a PID on the best match's horizontal offset gives omega at
//    a small fixed forward speed;
//  - when the tracked segment's area relative to the node's map segment
//    (both as fractions of their images) reaches `hop_area_ratio`, HOP to the
//    next plan node; at the last node, DONE once its ratio reaches
//    `done_area_ratio` and it is within `done_max_offset` of the centre.
// Deterministic; usable on a robot (any image source) or in the simulator.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/navigation/command.h"
#include "robohop/navigation/localize_frame.h"
#include "robohop/navigation/observation.h"

namespace robohop::navigation {

struct DiscreteOptions {
  float match_threshold = 0.9f;  // cosine similarity to accept a match, [-1, 1]
  double forward_speed = 0.4;    // m/s while tracking, >= 0
  double kp = 1.2;               // PID gains on the normalized offset (rad/s per unit)
  double ki = 0.0;
  double kd = 0.2;
  double max_omega = 1.5;        // |omega| clamp, > 0
  double search_omega = 0.8;     // |omega| while lost, > 0
  int max_lost_steps = 80;       // bounded search, >= 1
  double hop_area_ratio = 0.8;   // hop when tracked/reference area >= this, > 0
  double done_max_offset = 0.25; // last node must be this centred, (0, 1]
  // ... and this much larger than its map segment (the goal frame was seen
  // from about a metre away: get closer). > 0.
  double done_area_ratio = 1.3;
  int done_frames = 3;           // ... in this many frames in a row, [1, 1000]
  // Also match the next `lookahead` plan nodes (never the last one) and jump
  // to the furthest one seen (0 = only the current node, as in the paper).
  // [0, 1000].
  int lookahead = 3;
  // Context check of every candidate match (-1 = off): the observation as a
  // whole must localize (LocalizeFrame at match_threshold, whole map) within
  // this many frame hops (frames joined by inter-image edges,
  // FrameNeighbours) of the plan node's map frame, else the match is
  // refused as a false one (a segment that resembles the node somewhere
  // else). [-1, 1000].
  int verify_frame_hops = -1;
  // The same check for the done decision alone (-1 = off): at the last plan
  // node the goal counts as reached only while the view localizes within
  // this many frame hops of the goal node's frame; else the robot keeps
  // tracking (not lost). [-1, 1000].
  int done_frame_hops = -1;
  // Final approach by the goal's frame (0 = off): at the last plan node,
  // once it is matched, its offset is the goal node's map offset moved by
  // the alignment of its map frame with the observation (AlignFrame: the
  // median over mutual best matches) when that rests on at least this many
  // matches, instead of the one matched segment's offset; steering and the
  // done test use it. [0, 1000].
  int goal_align_min_matches = 0;
  // ... and the goal's views (GoalViews: its segment track confirmed by
  // the frames' alignment, the goal's point carried along) place it too:
  // of the goal's and its views' frames, the one that aligns on the most
  // matches places the goal at its carried point (a frame near the view,
  // where one shift holds).
  bool goal_align_views = false;

  // Each field once (core/fields.h): the names, ranges and docs every front
  // end derives (IsValid, JSON, --controller, Python, ROS).
  template <class V>
  void Describe(V& v) {
    using fields::AtLeast, fields::Above, fields::In, fields::OpenClosed;
    v(match_threshold, {.name = "match_threshold", .range = In(-1, 1), .unit = "cosine",
                        .doc = "similarity a segment needs to match the plan node"});
    v(forward_speed, {.name = "forward_speed", .range = AtLeast(0), .unit = "m/s", .doc = "v while tracking"});
    v(kp, {.name = "kp", .unit = "rad/s", .doc = "PID proportional gain on the normalized offset"});
    v(ki, {.name = "ki", .unit = "rad/s", .doc = "PID integral gain"});
    v(kd, {.name = "kd", .unit = "rad/s", .doc = "PID derivative gain"});
    v(max_omega, {.name = "max_omega", .range = Above(0), .unit = "rad/s", .doc = "|omega| clamp"});
    v(search_omega, {.name = "search_omega", .range = Above(0), .unit = "rad/s", .doc = "|omega| while lost"});
    v(max_lost_steps, {.name = "max_lost_steps", .range = AtLeast(1), .unit = "frames",
                       .doc = "lost frames in a row before FAILED"});
    v(hop_area_ratio, {.name = "hop_area_ratio", .range = Above(0),
                       .doc = "hop when the tracked / map segment area reaches this"});
    v(done_max_offset, {.name = "done_max_offset", .range = OpenClosed(0, 1), .unit = "of W/2",
                        .doc = "DONE only this near the centre"});
    v(done_area_ratio, {.name = "done_area_ratio", .range = Above(0),
                        .doc = "DONE when the last node's area ratio reaches this"});
    v(done_frames, {.name = "done_frames", .range = In(1, 1000), .unit = "frames",
                    .doc = "... in this many frames in a row"});
    v(lookahead, {.name = "lookahead", .range = In(0, 1000), .unit = "plan nodes",
                  .doc = "also match this many next plan nodes and jump to the furthest seen"});
    v(verify_frame_hops, {.name = "verify_frame_hops", .range = In(-1, 1000), .unit = "frame hops",
                          .doc = "refuse a match unless the view localizes this near the node's frame (-1 = off)"});
    v(done_frame_hops, {.name = "done_frame_hops", .range = In(-1, 1000), .unit = "frame hops",
                        .doc = "DONE only while the view localizes this near the goal's frame (-1 = off)"});
    v(goal_align_min_matches, {.name = "goal_align_min_matches", .range = In(0, 1000), .unit = "matches",
                               .doc = "final approach by the goal frame's alignment on this many (0 = off)"});
    v(goal_align_views, {.name = "goal_align_views", .doc = "the final approach aligns the goal's views too"});
  }
  bool IsValid(std::string* error) const;
};

class DiscreteController {
 public:
  // `node_descriptors` (map.NumNodes() rows, normalized; e.g. the
  // localizer's aggregated ones, matching what observations carry) must
  // outlive the controller, as must `map`. Throws robohop::Error on invalid
  // options, an empty plan or a node id out of range.
  // `done_reference`: the node whose map segment the last node's area is
  // compared with for "done" (e.g. ClosestGoalView of the last node); none =
  // the last node itself. `align_exclude` (one flag per node, or null; must
  // outlive the controller): nodes left out of the goal-frame alignment
  // (AlignFrame's `exclude`, e.g. NavigationMap::stuff()). `lost_steps`:
  // lost frames in a row it starts with (a plan made while lost takes the
  // count over from the one it replaces, so max_lost_steps bounds the whole
  // search), >= 0.
  DiscreteController(const TopologicalMap& map, const Matrix& node_descriptors,
                     std::vector<NodeId> plan, const DiscreteOptions& options = {},
                     std::optional<NodeId> done_reference = {},
                     const std::vector<bool>* align_exclude = nullptr, int lost_steps = 0);

  Command Step(const Observation& observation);

  std::size_t plan_step() const { return step_; }
  const std::vector<NodeId>& plan() const { return plan_; }
  bool finished() const { return finished_; }
  // Lost frames in a row so far (kLost; 0 while tracking).
  int lost_steps() const { return lost_steps_; }

 private:
  const TopologicalMap& map_;
  const Matrix& descriptors_;
  std::vector<NodeId> plan_;
  DiscreteOptions options_;
  NodeId done_reference_;
  const std::vector<bool>* align_exclude_ = nullptr;
  std::size_t step_ = 0;
  int lost_steps_ = 0;
  double search_sign_ = 1;
  double integral_ = 0, previous_error_ = 0;
  bool has_previous_ = false;
  int done_frames_ = 0;
  bool finished_ = false;
  ControlState final_state_ = ControlState::kDone;
  std::vector<std::vector<std::uint32_t>> frame_neighbours_;  // with verify_frame_hops >= 0
  std::vector<GoalView> goal_views_;  // with goal_align_min_matches > 0: the last node (and its views)
};

}  // namespace robohop::navigation
