// Continuous navigation (RoboHop Sec. III-E, and the authors' released
// controller): every frame
//  1. every observed segment is matched against all map nodes (one GEMM)
//     and the frame is localized to the map frame with the most matches
//     above `match_threshold` (optionally only near the previous one);
//  2. each observed segment is matched to its best node in the local submap
//     (map frames within +-submap_radius of the localized frame), kept when
//     the similarity passes `match_threshold` and the node reaches the goal;
//  3. at most one match: SEARCH (rotate in place, bounded by
//     max_search_steps in a row, then FAILED);
//  4. else MOVE: each match's horizontal offset is weighted by
//     exp(tau * (1 - l')) with l its node's path length to the goal and
//     l' = (l - l_min) / (l_max - l_min) over this frame's matches (the
//     nearest-to-goal match weighs e^tau times the farthest), omega =
//     -gain * weighted mean offset (offsets in units of W/2), v constant;
//     with `goal_lock`, matches of goal nodes alone steer once any is seen
//     (else matches of length 0, once any is seen);
//  5. DONE when a match of a goal node (of length 0 with
//     done_on_any_zero_length) covers at least goal_area_fraction of the
//     image and lies within goal_max_offset of the centre.
// With stall_steps > 0, progress that has not improved for that many MOVE
// frames turns the robot in place (SEARCH) until it improves (at most
// stall_steps frames, then the old best is forgotten): the way out of a
// dead end. Progress is the smallest matched path length and, among its
// matches, the fewest track steps (GoalDistances::TrackSteps;
// stall_counts_track_steps), so a robot
// advancing along a long segment track, where hops stay flat, is not taken
// for a stalled one.
// Path lengths come from one search from the goal set (GoalDistances).
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>
#include <string>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/navigation/command.h"
#include "robohop/navigation/goal_distances.h"
#include "robohop/navigation/localize_frame.h"
#include "robohop/navigation/observation.h"

namespace robohop::navigation {

struct ContinuousOptions {
  float match_threshold = 0.9f;  // [-1, 1]
  int submap_radius = 4;         // frames either side of the localized one, [0, 100000]
  // Localize only within this many frames of the previous localized frame
  // (0 = the whole map every frame). [0, 100000].
  int track_radius = 0;
  double tau = 3.0;              // path-length weighting exponent, >= 0
  double gain = 3.0;             // rad/s per unit of weighted offset, > 0
  double max_omega = 1.2;        // |omega| clamp, > 0
  double forward_speed = 0.4;    // m/s while moving, >= 0
  double search_omega = 0.8;     // |omega| while searching, > 0
  int max_search_steps = 80;     // [1, 1e6]
  double goal_area_fraction = 0.12;  // (0, 1]
  // ... and lies within this normalized offset of the centre (1 = anywhere;
  // pure rotation asks for the goal centred). (0, 1].
  double goal_max_offset = 1.0;
  bool goal_lock = true;
  bool done_on_any_zero_length = false;
  // Goal by its frame (0 = off): when the map frame of a goal node aligns
  // with the observation (AlignFrame: the median offset difference over
  // mutual best matches) on at least this many matches, the goal node is
  // expected at its map offset moved by that shift, matched or not; that
  // offset alone steers, and within goal_max_offset the goal is reached.
  // Sound for rotation in place (eval yaw); [0, 1000].
  int goal_align_min_matches = 0;
  // ... and only while the view localizes within this many frame hops of
  // the goal node's frame (FrameHopsFrom; -1 = anywhere). [-1, 1000].
  int goal_align_frame_hops = -1;
  // ... and the goal's views (GoalViews: its segment track, each edge
  // confirmed by the frames' alignment, with the goal's point carried
  // along) stand for the goal: in that alignment, in DONE and in
  // goal_lock, each placing the goal where the carried point says. A goal
  // far off its frame's centre is then placed from a frame near the view,
  // where one shift holds (pinhole shifts are uneven across the image).
  bool goal_align_views = false;
  int stall_steps = 0;           // [0, 1e6], 0 = off
  // Stall progress also counts track steps (off: the hop count alone; pure
  // rotation, where the robot never drives along a track).
  bool stall_counts_track_steps = true;
  // Multi-session maps (issue 26; a map of one session localizes and
  // matches the same either way). The tracking window and the submap keep
  // to the localized frame's session (frame ids are contiguous per
  // session: the window of a session's last frame does not run into the
  // next session's first). With `session_links`, the tracking window also
  // holds the frames of the other sessions joined to its frames by
  // cross-session edges, so the robot can move on to another traversal of
  // the place; and a frame of a newer session, linked to the voted frame's
  // submap, that at least `newer_session_votes` as many of the observed
  // segments match (one of its nodes above match_threshold) as the voted
  // frame is taken instead (the newest such session's best): where two
  // traversals saw the place, the newer shows it as it is now. Chosen in the simulator on seeds 101+
  // (docs/navigation.md, "Change").
  bool session_links = true;
  double newer_session_votes = 0.5;  // [0, 1]

  // Each field once (core/fields.h): the names, ranges and docs every front
  // end derives (IsValid, JSON, --controller, Python, ROS).
  template <class V>
  void Describe(V& v) {
    using fields::AtLeast, fields::Above, fields::In, fields::OpenClosed;
    v(match_threshold, {.name = "match_threshold", .range = In(-1, 1), .unit = "cosine",
                        .doc = "similarity a segment needs to match a node"});
    v(submap_radius, {.name = "submap_radius", .range = In(0, 100000), .unit = "frames",
                      .doc = "local submap: map frames either side of the localized one"});
    v(track_radius, {.name = "track_radius", .range = In(0, 100000), .unit = "frames",
                     .doc = "localize only within this many frames of the previous localized one (0 = whole map)"});
    v(tau, {.name = "tau", .range = AtLeast(0), .doc = "path-length weighting exponent"});
    v(gain, {.name = "gain", .range = Above(0), .unit = "rad/s", .doc = "omega per unit of weighted offset"});
    v(max_omega, {.name = "max_omega", .range = Above(0), .unit = "rad/s", .doc = "|omega| clamp"});
    v(forward_speed, {.name = "forward_speed", .range = AtLeast(0), .unit = "m/s", .doc = "v while moving"});
    v(search_omega, {.name = "search_omega", .range = Above(0), .unit = "rad/s", .doc = "|omega| while searching"});
    v(max_search_steps, {.name = "max_search_steps", .range = In(1, 1e6), .unit = "frames",
                         .doc = "searching frames in a row before FAILED"});
    v(goal_area_fraction, {.name = "goal_area_fraction", .range = OpenClosed(0, 1), .unit = "of the image",
                           .doc = "DONE when a goal match covers at least this much of the image"});
    v(goal_max_offset, {.name = "goal_max_offset", .range = OpenClosed(0, 1), .unit = "of W/2",
                        .doc = "... and lies within this offset of the centre (1 = anywhere)"});
    v(goal_lock, {.name = "goal_lock", .doc = "once a goal node is seen, its matches alone steer"});
    v(done_on_any_zero_length, {.name = "done_on_any_zero_length",
                                .doc = "DONE on any match of path length 0, not only a goal node's"});
    v(goal_align_min_matches, {.name = "goal_align_min_matches", .range = In(0, 1000), .unit = "matches",
                               .doc = "steer by the goal frame's alignment when it rests on this many (0 = off)"});
    v(goal_align_frame_hops, {.name = "goal_align_frame_hops", .range = In(-1, 1000), .unit = "frame hops",
                              .doc = "... only while the view localizes this near the goal's frame (-1 = anywhere)"});
    v(goal_align_views, {.name = "goal_align_views", .doc = "the goal's views (its segment track) stand for the goal"});
    v(stall_steps, {.name = "stall_steps", .range = In(0, 1e6), .unit = "frames",
                    .doc = "turn in place after this many MOVE frames without progress (0 = off)"});
    v(stall_counts_track_steps, {.name = "stall_counts_track_steps",
                                 .doc = "stall progress also counts track steps (off: hops alone)"});
    v(session_links, {.name = "session_links",
                      .doc = "multi-session maps: the tracking window also holds the other sessions' frames "
                             "linked to it by cross-session edges"});
    v(newer_session_votes, {.name = "newer_session_votes", .range = In(0, 1), .unit = "of the votes",
                            .doc = "multi-session maps, with session_links: localize in a newer session's linked "
                                   "frame that this fraction of the segments matching the voted frame match"});
  }
  bool IsValid(std::string* error) const;
};

class ContinuousController {
 public:
  // `map`, `node_descriptors` (NumNodes rows, normalized) and `distances`
  // (one per node) must outlive the controller, as must `align_exclude`
  // (one flag per node, or null): nodes left out of the goal-frame
  // alignment (AlignFrame's `exclude`, e.g. NavigationMap::stuff()). Throws
  // robohop::Error on invalid options or sizes.
  ContinuousController(const TopologicalMap& map, const Matrix& node_descriptors,
                       const GoalDistances& distances, const ContinuousOptions& options = {},
                       const std::vector<bool>* align_exclude = nullptr);

  Command Step(const Observation& observation);
  bool finished() const { return finished_; }
  std::optional<FrameId> localized_frame() const { return localized_; }

 private:
  // Turns towards a normalized horizontal offset (kMove at the forward
  // speed) and remembers which way to search when it is lost again.
  Command& MoveTowards(double offset, Command& cmd);
  // Node id range [first, last) of frames [a, b] clamped to the map.
  std::pair<std::size_t, std::size_t> NodeRange(long a, long b) const;
  // Node id range [first, last) of the frames within `radius` of `frame`
  // in its session.
  std::pair<std::size_t, std::size_t> SessionNodeRange(FrameId frame, long radius) const;
  // Multi-session maps with session_links: the voted frame, or the frame
  // of the newest session linked to its submap that at least
  // newer_session_votes as many of the observed segments (`rows`) match.
  std::optional<FrameId> PreferNewer(const Matrix& rows, std::optional<FrameId> best) const;

  const TopologicalMap& map_;
  const Matrix& descriptors_;
  const GoalDistances& distances_;
  ContinuousOptions options_;
  std::optional<FrameId> localized_;
  int search_steps_ = 0;
  std::pair<int, int> best_progress_{Planner::kUnreachable, Planner::kUnreachable};  // hops, steps
  int since_improved_ = 0;
  bool stalled_ = false;
  int stall_turn_ = 0;
  double search_sign_ = 1;
  bool finished_ = false;
  ControlState final_state_ = ControlState::kDone;
  bool IsGoal(NodeId node) const {
    return distances_.IsGoal(node) || (!view_correction_.empty() && std::isfinite(view_correction_[node.value]));
  }
  // Where the goal lies relative to a goal node's centroid in its frame
  // (0 for the goal nodes themselves; GoalView::offset - the node's offset).
  double Correction(NodeId node) const { return view_correction_.empty() ? 0.0 : view_correction_[node.value]; }

  std::vector<GoalView> goal_views_;     // with goal_align_min_matches > 0: the goal nodes (and their views)
  std::vector<double> view_correction_;  // ... with goal_align_views: per node, NaN when not a view
  const std::vector<bool>* align_exclude_ = nullptr;
  std::vector<std::vector<std::uint32_t>> frame_neighbours_;  // ... and goal_align_frame_hops >= 0
  // Multi-session maps with session_links: per frame, the frames of other
  // sessions joined to it by a cross-session edge (sorted; empty else).
  std::vector<std::vector<std::uint32_t>> linked_frames_;
};

}  // namespace robohop::navigation
