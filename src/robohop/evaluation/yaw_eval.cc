// Pure-rotation goal turning on a panorama (see yaw_eval.h).
#include "robohop/evaluation/yaw_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <set>
#include <unordered_map>

#include "robohop/core/disjoint_sets.h"
#include "robohop/core/error.h"
#include "robohop/localization/localizer.h"

namespace robohop {

YawEvalOptions::YawEvalOptions() {
  split.frames = 36;
  split.fov_deg = 90;
  split.width = 320;
  split.height = 240;
  build.graph.close_loop = true;
  // The controllers' own defaults, not the simulator-tuned ones ...
  navigator.continuous = navigation::ContinuousOptions{};
  navigator.discrete = navigation::DiscreteOptions{};
  navigation::DiscreteOptions& discrete = navigator.discrete;
  navigation::ContinuousOptions& continuous = navigator.continuous;
  // ... for pure rotation: areas barely change, so hops happen as soon as
  // the node is fully in view, and the goal must end up centred.
  discrete.hop_area_ratio = 0.7;
  discrete.done_max_offset = 0.05;
  discrete.done_area_ratio = 0.7;
  discrete.done_frames = 1;
  discrete.forward_speed = 0;
  continuous.forward_speed = 0;
  continuous.goal_area_fraction = 0.002;
  continuous.goal_max_offset = 0.05;
  continuous.stall_steps = 15;
  continuous.stall_counts_track_steps = false;  // turning in place: hops alone (0.75 -> 0.90 on the panorama)
  continuous.tau = 6;
  continuous.match_threshold = 0.95f;
  discrete.match_threshold = 0.95f;
  // Against false matches (issue 14, docs/navigation.md): a discrete match
  // counts only when the view localizes within 1 frame hop of the node's
  // frame, and both modes place the goal through its map frame's alignment
  // (3 agreeing mutual matches; continuous: only within 1 frame hop).
  discrete.verify_frame_hops = 1;
  discrete.goal_align_min_matches = 3;
  continuous.goal_align_min_matches = 3;
  continuous.goal_align_frame_hops = 1;
  // A goal far off its frame's centre is placed from its verified view in
  // a frame near the view (GoalViews, the goal's point carried along the
  // track). Chosen on seed 2, 100 trials, continuous, on both panoramas:
  // off 0.85 / 0.87 (panocontext / pano2room), views placing the goal at
  // their own centroid 0.90 / 0.92, at the carried point 0.91 / 0.95
  // (docs/navigation.md); seed 1 (20 trials) and seed 3 report it.
  continuous.goal_align_views = true;
  // The same for the discrete final approach, chosen on seed 2, 100
  // trials, --mode discrete: 0.84 -> 0.89 on panocontext, 0.95 -> 0.98 on
  // pano2room.
  discrete.goal_align_views = true;
  // The discrete plan starts from the localizer's threshold; the trial's
  // step budget bounds the search for it.
  navigator.start_threshold = LocalizerOptions{}.match_threshold;
  navigator.max_unlocalized_steps = 1000000;
  // Turning in place, a lost plan node is found again by the search; the
  // simulator's replanning is not used here.
  navigator.replan_lost_steps = 0;
}

bool YawEvalOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!split.IsValid(error)) return false;
  if (!build.IsValid(error)) return false;
  if (!navigation_map.IsValid(error)) return false;
  if (!fields::CheckRanges(*this, error)) return false;
  if (split.frames < 2) return fail("frames must be >= 2 (views of the mapping turn), got " + std::to_string(split.frames));
  if (modes.empty()) return fail("modes must not be empty");
  return navigator.IsValid(error);
}

namespace {

PanoView ViewAt(const PanoSplitOptions& split, double heading_deg) {
  PanoView v;
  v.yaw_deg = WrapDegrees(heading_deg);
  v.pitch_deg = split.pitch_deg;
  v.fov_deg = split.fov_deg;
  v.width = split.width;
  v.height = split.height;
  return v;
}

}  // namespace

NodeId YawGoalNode(const TopologicalMap& map, const std::vector<bool>& stuff, FrameId frame) {
  Require(stuff.size() == map.NumNodes(), "yaw goal: stuff flags size != map nodes");
  Require(frame.value < map.NumFrames(), "yaw goal: frame " + std::to_string(frame.value) + " out of range");
  const auto [first, last] = map.FrameNodes(frame);
  const Frame& f = map.frames[frame.value];
  std::optional<NodeId> best;
  double best_score = 1e300;
  for (int pass = 0; pass < 3 && !best; ++pass)
    for (std::uint32_t n = first.value; n < last.value; ++n) {
      if (pass < 2 && stuff[n]) continue;
      if (pass == 0 && map.segments[n].area < 0.01 * f.width * f.height) continue;
      const double d = std::abs(map.nodes[n].x - f.width / 2.0);
      if (d < best_score) {
        best_score = d;
        best = NodeId(n);
      }
    }
  Require(best.has_value(), "yaw goal: frame " + std::to_string(frame.value) + " has no nodes");
  return *best;
}

TrackExtent LargestSegmentTrack(const TopologicalMap& graph) {
  std::vector<int> parent, size;
  DisjointSets sets{parent, size};
  sets.Reset(static_cast<int>(graph.NumNodes()));
  for (const Edge& e : graph.edges) {
    if (!JoinsImages(e.type)) continue;  // inter and cross-session edges (both cost 0)
    const int a = sets.Find(static_cast<int>(e.source.value)), b = sets.Find(static_cast<int>(e.target.value));
    if (a != b) sets.Join(a, b);
  }
  std::unordered_map<int, std::pair<std::size_t, std::set<std::uint32_t>>> tracks;
  for (std::uint32_t n = 0; n < graph.NumNodes(); ++n) {
    auto& t = tracks[sets.Find(static_cast<int>(n))];
    ++t.first;
    t.second.insert(graph.nodes[n].frame.value);
  }
  TrackExtent best;
  for (const auto& [r, t] : tracks)
    if (t.first > best.nodes || (t.first == best.nodes && t.second.size() > best.frames))
      best = {t.first, t.second.size()};
  return best;
}

YawEvalResult EvaluateYaw(const cv::Mat& pano, const YawEvalOptions& options) {
  RequireValid(options, "invalid yaw evaluation options");
  Require(!pano.empty(), "yaw evaluation: the panorama is empty");
  const auto t0 = std::chrono::steady_clock::now();
  YawEvalResult result;
  MapBuildOptions build = options.build;
  build.graph.close_loop = true;
  build.processing_width = options.split.width;
  const std::vector<PanoView> views = PanoViews(options.split);
  std::vector<cv::Mat> images;
  for (const PanoView& v : views) images.push_back(RenderPanoView(pano, v));
  const std::shared_ptr<const navigation::NavigationMap> nav_map = navigation::NavigationMap::Create(
      std::make_shared<const TopologicalMap>(BuildMapFromImages(images, build)), options.navigation_map, build);
  const TopologicalMap& map = nav_map->map();
  result.map_frames = map.NumFrames();
  result.map_nodes = map.NumNodes();
  result.map_edges = map.edges.size();
  result.largest_track = LargestSegmentTrack(nav_map->planning_graph());
  const cv::Size size(options.split.width, options.split.height);

  std::mt19937 rng(options.seed);
  std::size_t successes = 0;
  for (const navigation::ControllerMode mode : options.modes) {
    std::size_t mode_successes = 0;
    for (int t = 0; t < options.trials; ++t) {
      YawTrial trial;
      trial.mode = mode;
      trial.goal_frame = static_cast<std::uint32_t>(rng() % map.NumFrames());
      trial.start_heading_deg = static_cast<double>(rng() % 36000) / 100.0;
      const NodeId goal = YawGoalNode(map, nav_map->stuff(), FrameId(trial.goal_frame));
      trial.goal_node = goal.value;
      const LonLat goal_dir = ViewPixelToLonLat(views[trial.goal_frame],
                                                {map.nodes[goal.value].x, map.nodes[goal.value].y});
      trial.goal_lon_deg = goal_dir.lon_deg;
      navigation::NavigatorOptions navigator_options = options.navigator;
      navigator_options.mode = mode;
      navigation::Navigator navigator(nav_map, navigator_options);
      navigator.SetGoal({goal}, navigation::UnreachableGoal::kAccept);  // an unreachable goal is a failed trial
      double heading = trial.start_heading_deg;
      navigation::ControlState state = navigation::ControlState::kSearch;
      for (int step = 0; step < options.max_steps; ++step) {
        const navigation::NavigationStep s = navigator.Step(RenderPanoView(pano, ViewAt(options.split, heading)));
        const navigation::Command& cmd = s.command;
        state = cmd.state;
        trial.steps = step + 1;
        if (options.trace) {
          const PanoView here = ViewAt(options.split, heading);
          const auto gp = LonLatToViewPixel(here, goal_dir);
          YawTrial::Step st{WrapDegrees(heading), cmd.omega, navigation::ControlStateName(cmd.state),
                            static_cast<int>(cmd.matches.size()), cmd.min_path_length,
                            gp ? gp->x - size.width / 2.0 : 1e9};
          const navigation::Observation& obs = navigator.last_observation();
          for (const navigation::SegmentMatch& m : cmd.matches) {
            const Node& node = map.nodes[m.node.value];
            const auto truth = LonLatToViewPixel(here, ViewPixelToLonLat(views[node.frame.value], {node.x, node.y}));
            const double seen_x = m.segment < obs.segments.size() ? obs.segments[m.segment].centroid_x : -1e9;
            if (!truth || std::abs(truth->x - seen_x) > 0.1 * size.width) ++st.false_matches;
          }
          if (cmd.target) st.target_node = static_cast<int>(cmd.target->value);
          if (cmd.localized_frame) st.localized_frame = static_cast<int>(cmd.localized_frame->value);
          trial.trace.push_back(std::move(st));
        }
        if (s.Final()) break;
        heading -= cmd.omega * options.dt * 180.0 / M_PI;
      }
      trial.final_heading_deg = WrapDegrees(heading);
      trial.final_state = navigation::ControlStateName(state);
      const auto px = LonLatToViewPixel(ViewAt(options.split, heading), goal_dir);
      trial.final_offset_px = px ? px->x - size.width / 2.0 : size.width;
      trial.success = px && std::abs(trial.final_offset_px) <= options.tolerance * size.width;
      mode_successes += trial.success;
      result.trials.push_back(trial);
    }
    result.success_rate_per_mode.emplace_back(mode, static_cast<double>(mode_successes) / options.trials);
    successes += mode_successes;
  }
  result.success_rate = static_cast<double>(successes) / result.trials.size();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace robohop
