#include "robohop/navigation/continuous_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "robohop/core/error.h"
#include "robohop/localization/localizer.h"
#include "robohop/navigation/localize_frame.h"

namespace robohop::navigation {

bool ContinuousOptions::IsValid(std::string* error) const {
  // The declared ranges (Describe); no cross-field rule.
  return fields::CheckRanges(*this, error);
}

ContinuousController::ContinuousController(const TopologicalMap& map, const Matrix& node_descriptors,
                                           const GoalDistances& distances,
                                           const ContinuousOptions& options,
                                           const std::vector<bool>* align_exclude)
    : map_(map), descriptors_(node_descriptors), distances_(distances), options_(options),
      align_exclude_(align_exclude) {
  RequireValid(options_, "invalid continuous controller options");
  Require(map_.NumNodes() > 0, "continuous controller: the map has no nodes");
  Require(static_cast<std::size_t>(descriptors_.rows()) == map_.NumNodes(),
          "continuous controller: node descriptors rows != map nodes");
  Require(distances_.size() == map_.NumNodes(), "continuous controller: path lengths != map nodes");
  if (options_.goal_align_min_matches > 0) {
    std::vector<NodeId> goals;
    for (std::uint32_t n = 0; n < map_.NumNodes(); ++n)
      if (distances_.IsGoal(NodeId(n))) goals.push_back(NodeId(n));
    if (options_.goal_align_views) {
      goal_views_ = GoalViews(map_, descriptors_, goals, options_.match_threshold, options_.goal_align_min_matches,
                              kAlignTolerance, align_exclude_);
      view_correction_.assign(map_.NumNodes(), std::numeric_limits<double>::quiet_NaN());
      for (const GoalView& v : goal_views_) view_correction_[v.node.value] = v.offset - NormalizedOffset(map_, v.node);
    } else {
      for (NodeId g : goals) goal_views_.push_back({g, NormalizedOffset(map_, g)});
    }
  }
  if (options_.goal_align_min_matches > 0 && options_.goal_align_frame_hops >= 0)
    frame_neighbours_ = FrameNeighbours(map_);
  if (options_.session_links && map_.NumSessions() > 1) {
    linked_frames_.resize(map_.NumFrames());
    for (const Edge& e : map_.edges) {
      if (e.type != EdgeType::kCrossSession || e.source.value >= map_.NumNodes() || e.target.value >= map_.NumNodes())
        continue;
      const std::uint32_t a = map_.nodes[e.source.value].frame.value, b = map_.nodes[e.target.value].frame.value;
      linked_frames_[a].push_back(b);
      linked_frames_[b].push_back(a);
    }
    for (auto& l : linked_frames_) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
  }
}

std::pair<std::size_t, std::size_t> ContinuousController::SessionNodeRange(FrameId frame, long radius) const {
  const auto [first, end] = map_.SessionFrames(map_.frames[frame.value].session);
  const long f = static_cast<long>(frame.value);
  return NodeRange(std::max(f - radius, static_cast<long>(first.value)),
                   std::min(f + radius, static_cast<long>(end.value) - 1));
}

std::optional<FrameId> ContinuousController::PreferNewer(const Matrix& rows, std::optional<FrameId> best) const {
  if (!best || linked_frames_.empty() || rows.rows() == 0) return best;
  // A frame's support: the observed segments matching one of its nodes
  // (not only their best node in the window: where two sessions saw one
  // place, a segment's best node is either session's).
  auto support = [&](std::uint32_t frame) {
    const auto [first, last] = map_.FrameNodes(FrameId(frame));
    if (last.value <= first.value) return 0;
    const Matrix sims = rows * descriptors_.middleRows(first.value, last.value - first.value).transpose();
    int n = 0;
    for (Eigen::Index q = 0; q < sims.rows(); ++q) n += sims.row(q).maxCoeff() >= options_.match_threshold ? 1 : 0;
    return n;
  };
  // Candidates: the frames of newer sessions linked to the voted frame's
  // submap (another traversal of the place, not another place).
  const std::uint32_t voted_session = map_.frames[best->value].session;
  std::vector<std::uint32_t> near;
  const auto [first, end] = map_.SessionFrames(voted_session);
  const long f = static_cast<long>(best->value), r = options_.submap_radius;
  for (long g = std::max(f - r, static_cast<long>(first.value)); g <= std::min(f + r, static_cast<long>(end.value) - 1);
       ++g)
    for (const std::uint32_t l : linked_frames_[g])
      if (map_.frames[l].session > voted_session) near.push_back(l);
  std::sort(near.begin(), near.end());
  near.erase(std::unique(near.begin(), near.end()), near.end());
  if (near.empty()) return best;
  const int best_support = support(best->value);
  std::optional<FrameId> out = best;
  std::uint32_t session = voted_session;
  int out_support = 0;
  for (const std::uint32_t g : near) {
    const int n = support(g);
    if (n == 0 || n < options_.newer_session_votes * best_support) continue;
    const std::uint32_t s = map_.frames[g].session;
    if (s > session || (s == session && n > out_support)) {
      session = s;
      out = FrameId(g);
      out_support = n;
    }
  }
  return out;
}

std::pair<std::size_t, std::size_t> ContinuousController::NodeRange(long a, long b) const {
  const long frames = static_cast<long>(map_.NumFrames());
  a = std::clamp(a, 0L, frames - 1);
  b = std::clamp(b, 0L, frames - 1);
  const auto first = map_.FrameNodes(FrameId(static_cast<std::uint32_t>(a))).first.value;
  const auto last = map_.FrameNodes(FrameId(static_cast<std::uint32_t>(b))).second.value;
  return {first, last};
}

Command ContinuousController::Step(const Observation& obs) {
  Command cmd;
  if (finished_) {
    cmd.state = final_state_;
    cmd.localized_frame = localized_;
    return cmd;
  }
  const Matrix& rows = obs.MatchRows();
  // 1. Localize by voting (whole map, or near the previous frame in its
  // session, and with session_links the frames of other sessions linked to
  // those).
  std::vector<std::pair<std::size_t, std::size_t>> ranges;  // node ranges [lo, hi)
  if (localized_ && options_.track_radius > 0) {
    ranges.push_back(SessionNodeRange(*localized_, options_.track_radius));
    if (!linked_frames_.empty()) {
      const auto [first, end] = map_.SessionFrames(map_.frames[localized_->value].session);
      const long f = static_cast<long>(localized_->value);
      std::vector<std::uint32_t> linked;
      for (long g = std::max(f - options_.track_radius, static_cast<long>(first.value));
           g <= std::min(f + options_.track_radius, static_cast<long>(end.value) - 1); ++g)
        linked.insert(linked.end(), linked_frames_[g].begin(), linked_frames_[g].end());
      std::sort(linked.begin(), linked.end());
      linked.erase(std::unique(linked.begin(), linked.end()), linked.end());
      for (std::size_t i = 0; i < linked.size();) {  // runs of consecutive frames, one range each
        std::size_t j = i + 1;
        while (j < linked.size() && linked[j] == linked[j - 1] + 1) ++j;
        ranges.push_back(NodeRange(linked[i], linked[j - 1]));
        i = j;
      }
    }
  } else {
    ranges.push_back({0, map_.NumNodes()});
  }
  if (rows.rows() > 0) {
    std::vector<float> best(static_cast<std::size_t>(rows.rows()), -2.f);
    std::vector<std::size_t> best_node(best.size(), 0);
    for (const auto& [lo, hi] : ranges) {
      if (hi <= lo) continue;
      const Matrix sims = rows * descriptors_.middleRows(lo, hi - lo).transpose();
      for (Eigen::Index q = 0; q < sims.rows(); ++q) {
        Eigen::Index j = 0;
        const float s = sims.row(q).maxCoeff(&j);
        if (s > best[q]) best[q] = s, best_node[q] = lo + j;
      }
    }
    std::vector<NodeMatch> votes;
    for (std::size_t q = 0; q < best.size(); ++q) {
      if (best[q] < options_.match_threshold) continue;
      const NodeId node(static_cast<std::uint32_t>(best_node[q]));
      votes.push_back({static_cast<std::uint32_t>(q), node, map_.nodes[node.value].frame, best[q]});
    }
    if (const auto voted = PreferNewer(rows, VoteFrame(votes))) localized_ = voted;
  }
  cmd.localized_frame = localized_;
  // 2. Match against the submap.
  if (localized_ && rows.rows() > 0) {
    auto [a, b] = SessionNodeRange(*localized_, options_.submap_radius);
    const Matrix sims = rows * descriptors_.middleRows(a, b - a).transpose();
    for (Eigen::Index q = 0; q < sims.rows(); ++q) {
      Eigen::Index j = 0;
      const float s = sims.row(q).maxCoeff(&j);
      const NodeId node(static_cast<std::uint32_t>(a + j));
      if (s < options_.match_threshold || !distances_.Reachable(node)) continue;
      SegmentMatch m;
      m.segment = static_cast<std::uint32_t>(q);
      m.node = node;
      m.similarity = s;
      m.path_length = distances_.At(node);
      m.track_steps = distances_.TrackSteps(node);
      m.offset = NormalizedOffset(obs.segments[q], obs.image_size);
      cmd.matches.push_back(m);
    }
  }
  // Goal by its frame: the best aligned goal frame (or view) places the goal.
  if (options_.goal_align_min_matches > 0 && rows.rows() > 0) {
    std::vector<int> near;  // frame hops from the localized frame
    if (options_.goal_align_frame_hops >= 0 && localized_)
      near = FrameHopsFrom(frame_neighbours_, *localized_, options_.goal_align_frame_hops);
    const std::optional<double> goal =
        PlaceGoal(map_, descriptors_, obs, goal_views_, options_.match_threshold, options_.goal_align_min_matches,
                  align_exclude_, options_.goal_align_frame_hops >= 0 ? &near : nullptr);
    if (goal) {
      const double offset = *goal;
      search_steps_ = 0;
      cmd.min_path_length = 0;
      if (std::abs(offset) <= options_.goal_max_offset) {
        finished_ = true;
        final_state_ = cmd.state = ControlState::kDone;
        return cmd;
      }
      return MoveTowards(offset, cmd);
    }
  }
  // 3. Search when at most one segment matched.
  if (cmd.matches.size() <= 1) {
    cmd.state = ControlState::kSearch;
    if (++search_steps_ > options_.max_search_steps) {
      finished_ = true;
      final_state_ = cmd.state = ControlState::kFailed;
      return cmd;
    }
    cmd.omega = search_sign_ * options_.search_omega;
    return cmd;
  }
  search_steps_ = 0;
  // 4. Path-length weighted offset.
  int l_min = Planner::kUnreachable, l_max = 0;
  for (const SegmentMatch& m : cmd.matches) {
    l_min = std::min(l_min, m.path_length);
    l_max = std::max(l_max, m.path_length);
  }
  cmd.min_path_length = l_min;
  int steps_min = options_.stall_counts_track_steps ? Planner::kUnreachable : 0;
  for (const SegmentMatch& m : cmd.matches)
    if (m.path_length == l_min) steps_min = std::min(steps_min, m.track_steps);
  const std::pair<int, int> progress{l_min, steps_min};
  bool goal_seen = false;
  for (const SegmentMatch& m : cmd.matches) goal_seen = goal_seen || IsGoal(m.node);
  auto steers = [&](const SegmentMatch& m) {
    if (!options_.goal_lock) return true;
    if (goal_seen) return IsGoal(m.node);
    return l_min != 0 || m.path_length == 0;
  };
  double sum_w = 0, sum_wx = 0;
  bool done = false;
  for (SegmentMatch& m : cmd.matches) {
    if (!steers(m)) continue;
    const double l =
        l_max > l_min ? static_cast<double>(m.path_length - l_min) / (l_max - l_min) : 0.0;
    m.weight = std::exp(options_.tau * (1.0 - l));
    sum_w += m.weight;
    const double offset = IsGoal(m.node) ? m.offset + Correction(m.node) : m.offset;
    sum_wx += m.weight * offset;
    const bool goal = IsGoal(m.node) || (options_.done_on_any_zero_length && m.path_length == 0);
    if (goal && std::abs(offset) <= options_.goal_max_offset &&
        AreaFraction(obs.segments[m.segment], obs.image_size) >= options_.goal_area_fraction)
      done = true;
  }
  const double mean_offset = sum_w > 0 ? sum_wx / sum_w : 0.0;
  if (done) {
    finished_ = true;
    final_state_ = cmd.state = ControlState::kDone;
    return cmd;
  }
  // Stall: no progress for stall_steps frames -> turn until some.
  if (progress < best_progress_) {
    best_progress_ = progress;
    since_improved_ = 0;
    stalled_ = false;
    stall_turn_ = 0;
  } else if (options_.stall_steps > 0 && l_min > 0 && ++since_improved_ > options_.stall_steps) {
    stalled_ = true;
  }
  if (stalled_) {
    if (++stall_turn_ > options_.stall_steps) {  // bounded: forget the old best
      stalled_ = false;
      best_progress_ = progress;
      since_improved_ = stall_turn_ = 0;
    }
  }
  if (stalled_) {
    cmd.state = ControlState::kSearch;
    cmd.omega = search_sign_ * options_.search_omega;
    return cmd;
  }
  return MoveTowards(mean_offset, cmd);
}

Command& ContinuousController::MoveTowards(double offset, Command& cmd) {
  search_sign_ = offset > 0 ? -1 : 1;
  cmd.state = ControlState::kMove;
  cmd.omega = std::clamp(-options_.gain * offset, -options_.max_omega, options_.max_omega);
  cmd.v = options_.forward_speed;
  return cmd;
}

}  // namespace robohop::navigation
