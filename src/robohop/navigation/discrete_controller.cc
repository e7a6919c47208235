#include "robohop/navigation/discrete_controller.h"

#include <algorithm>
#include <cmath>

#include "robohop/core/error.h"
#include "robohop/navigation/localize_frame.h"

namespace robohop::navigation {

bool DiscreteOptions::IsValid(std::string* error) const {
  // The declared ranges (Describe); no cross-field rule.
  return fields::CheckRanges(*this, error);
}

DiscreteController::DiscreteController(const TopologicalMap& map, const Matrix& node_descriptors,
                                       std::vector<NodeId> plan, const DiscreteOptions& options,
                                       std::optional<NodeId> done_reference,
                                       const std::vector<bool>* align_exclude, int lost_steps)
    : map_(map), descriptors_(node_descriptors), plan_(std::move(plan)), options_(options),
      align_exclude_(align_exclude), lost_steps_(lost_steps) {
  RequireValid(options_, "invalid discrete controller options");
  Require(lost_steps >= 0, "discrete controller: lost_steps must be >= 0");
  Require(!plan_.empty(), "discrete controller: the plan is empty");
  done_reference_ = done_reference.value_or(plan_.back());
  Require(done_reference_.value < map_.NumNodes(), "discrete controller: done reference node " +
                                                       std::to_string(done_reference_.value) + " out of range");
  Require(static_cast<std::size_t>(descriptors_.rows()) == map_.NumNodes(),
          "discrete controller: node descriptors rows != map nodes");
  for (NodeId n : plan_)
    Require(n.value < map_.NumNodes(), "discrete controller: plan node " + std::to_string(n.value) +
                                           " out of range");
  if (options_.verify_frame_hops >= 0 || options_.done_frame_hops >= 0) frame_neighbours_ = FrameNeighbours(map_);
  if (options_.goal_align_min_matches > 0)
    goal_views_ = options_.goal_align_views
                      ? GoalViews(map_, descriptors_, {plan_.back()}, options_.match_threshold,
                                  options_.goal_align_min_matches, kAlignTolerance, align_exclude_)
                      : std::vector<GoalView>{{plan_.back(), NormalizedOffset(map_, plan_.back())}};
}

namespace {

double ReferenceAreaFraction(const TopologicalMap& map, NodeId node) {
  const Frame& f = map.frames[map.nodes[node.value].frame.value];
  return static_cast<double>(map.segments[node.value].area) / std::max(1, f.width * f.height);
}

}  // namespace

Command DiscreteController::Step(const Observation& obs) {
  Command cmd;
  if (finished_) {
    cmd.state = final_state_;
    cmd.target = plan_[step_];
    cmd.plan_step = step_;
    return cmd;
  }
  const Matrix& rows = obs.MatchRows();
  // Best observed segment for the current node and the next `lookahead` ones;
  // the furthest node seen above the threshold becomes the target.
  // The lookahead never jumps onto the last node (the goal): it is only
  // reached by hopping from the one before it.
  const std::size_t last =
      std::max(step_, std::min(plan_.size() >= 2 ? plan_.size() - 2 : 0, step_ + options_.lookahead));
  int best_segment = -1;
  float best_sim = -2.f;
  // Frames near where the observation localizes (verify_frame_hops).
  std::vector<int> near;
  const int near_hops = std::max(options_.verify_frame_hops, options_.done_frame_hops);
  if (near_hops >= 0 && rows.rows() > 0)
    if (const auto here = LocalizeFrame(map_, descriptors_, obs, options_.match_threshold))
      near = FrameHopsFrom(frame_neighbours_, *here, near_hops);
  auto within = [&](NodeId node, int hops) {
    if (near.empty()) return false;
    const int h = near[map_.nodes[node.value].frame.value];
    return h >= 0 && h <= hops;
  };
  auto consistent = [&](NodeId node) {
    return options_.verify_frame_hops < 0 || within(node, options_.verify_frame_hops);
  };
  if (rows.rows() > 0) {
    for (std::size_t j = last + 1; j-- > step_;) {
      Eigen::Index seg = 0;
      const float sim = (rows * descriptors_.row(plan_[j].value).transpose()).maxCoeff(&seg);
      if (sim >= options_.match_threshold && consistent(plan_[j])) {
        if (j != step_) has_previous_ = false;  // a new target: restart the derivative
        step_ = j;
        best_segment = static_cast<int>(seg);
        best_sim = sim;
        break;
      }
    }
  }
  cmd.target = plan_[step_];
  cmd.plan_step = step_;
  if (best_segment < 0) {
    done_frames_ = 0;
    cmd.state = ControlState::kLost;
    integral_ = 0;
    has_previous_ = false;
    if (++lost_steps_ > options_.max_lost_steps) {
      finished_ = true;
      final_state_ = cmd.state = ControlState::kFailed;
      return cmd;
    }
    cmd.omega = search_sign_ * options_.search_omega;
    return cmd;
  }
  lost_steps_ = 0;
  const Segment& seg = obs.segments[best_segment];
  double e = NormalizedOffset(seg, obs.image_size);
  const bool at_last = step_ + 1 == plan_.size();
  if (at_last && options_.goal_align_min_matches > 0) {
    if (const std::optional<double> goal = PlaceGoal(map_, descriptors_, obs, goal_views_, options_.match_threshold,
                                                     options_.goal_align_min_matches, align_exclude_))
      e = *goal;
  }
  search_sign_ = e > 0 ? -1 : 1;  // search towards where it was last seen
  integral_ += e;
  const double de = has_previous_ ? e - previous_error_ : 0.0;
  previous_error_ = e;
  has_previous_ = true;
  cmd.omega = std::clamp(-(options_.kp * e + options_.ki * integral_ + options_.kd * de),
                         -options_.max_omega, options_.max_omega);
  cmd.area_ratio = AreaFraction(seg, obs.image_size) /
                   std::max(1e-12, ReferenceAreaFraction(map_, at_last ? done_reference_ : plan_[step_]));
  cmd.matches.push_back({static_cast<std::uint32_t>(best_segment), plan_[step_], best_sim, -1, 1.0, e});
  if (!at_last || cmd.area_ratio < options_.done_area_ratio) done_frames_ = 0;
  if (cmd.area_ratio >= (at_last ? options_.done_area_ratio : options_.hop_area_ratio)) {
    if (at_last) {
      const bool placed = options_.done_frame_hops < 0 || within(plan_[step_], options_.done_frame_hops);
      if (!placed) done_frames_ = 0;
      if (placed && std::abs(e) <= options_.done_max_offset && ++done_frames_ >= options_.done_frames) {
        finished_ = true;
        final_state_ = cmd.state = ControlState::kDone;
        cmd.v = cmd.omega = 0;
        return cmd;
      }
      cmd.state = ControlState::kTrack;  // reached but off-centre: turn in place
      return cmd;
    }
    cmd.state = ControlState::kHop;
    cmd.v = options_.forward_speed;
    ++step_;
    integral_ = 0;
    has_previous_ = false;
    return cmd;
  }
  cmd.state = ControlState::kTrack;
  cmd.v = options_.forward_speed;
  return cmd;
}

}  // namespace robohop::navigation
