// The closed loop: localize, plan, control (see navigator.h).
#include "robohop/navigation/navigator.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>

#include "robohop/core/error.h"
#include "robohop/localization/localizer.h"
#include "robohop/navigation/localize_frame.h"
#include "robohop/queries/text_encoder.h"
#include "robohop/queries/text_query.h"

namespace robohop::navigation {

const char* ControllerModeName(ControllerMode mode) { return fields::NameOf(mode); }

ControllerMode ParseControllerMode(const std::string& name, const std::string& option) {
  return fields::ParseEnum<ControllerMode>(name, option);
}

const char* StopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::kNone: return "none";
    case StopReason::kNoGoal: return "no goal";
    case StopReason::kGoalReached: return "goal reached";
    case StopReason::kUnreachable: return "goal unreachable";
    case StopReason::kLostTooLong: return "lost too long";
    case StopReason::kSearchExhausted: return "search exhausted";
    case StopReason::kStopped: return "stopped";
  }
  return "unknown";
}

bool NavigationMapOptions::IsValid(std::string* error) const {
  return fields::CheckRanges(*this, error);  // the declared ranges (Describe); no cross-field rule
}

namespace {

MapBuildOptions BuildOptionsOf(const TopologicalMap& map, const std::optional<MapBuildOptions>& build) {
  if (build) return *build;
  return robohop::BuildOptionsOf(map);
}

// Drops from `graph` (the planning graph of `map`) the cross-session edges
// whose pair rests on fewer than `min_inliers` matches and, with
// support > 0, those whose frame pair (fa, fb) has no other linked frame
// pair (fa', fb') with |fa' - fa| <= support and |fb' - fb| <= support among
// the edges kept by the first rule. O(E log E + pairs x (2 support + 1)^2 log).
void KeepSupportedCrossSessionEdges(const TopologicalMap& map, TopologicalMap* graph, int min_inliers, int support) {
  auto frame_of = [&](NodeId n) { return map.nodes[n.value].frame.value; };
  auto pair_of = [&](const Edge& e) {
    const std::uint32_t a = frame_of(e.source), b = frame_of(e.target);
    return std::make_pair(std::min(a, b), std::max(a, b));
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const Edge& e : graph->edges)
    if (e.type == EdgeType::kCrossSession && e.inliers >= static_cast<std::uint32_t>(min_inliers))
      pairs.push_back(pair_of(e));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  auto supported = [&](std::pair<std::uint32_t, std::uint32_t> p) {
    if (support <= 0) return true;
    for (long da = -support; da <= support; ++da)
      for (long db = -support; db <= support; ++db) {
        if (da == 0 && db == 0) continue;
        const long a = static_cast<long>(p.first) + da, b = static_cast<long>(p.second) + db;
        if (a < 0 || b < 0) continue;
        if (std::binary_search(pairs.begin(), pairs.end(),
                               std::make_pair(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b))))
          return true;
      }
    return false;
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> kept;
  for (const auto& p : pairs)
    if (supported(p)) kept.push_back(p);
  std::erase_if(graph->edges, [&](const Edge& e) {
    return e.type == EdgeType::kCrossSession &&
           (e.inliers < static_cast<std::uint32_t>(min_inliers) ||
            !std::binary_search(kept.begin(), kept.end(), pair_of(e)));
  });
}

}  // namespace

std::shared_ptr<const NavigationMap> NavigationMap::Create(std::shared_ptr<const TopologicalMap> map,
                                                           const NavigationMapOptions& options,
                                                           const std::optional<MapBuildOptions>& build) {
  RequireValid(options, "invalid navigation map options");
  Require(map != nullptr, "navigation map: no map");
  Require(map->NumNodes() > 0, "navigation map: the map has no nodes");
  LocalizerOptions loc;
  loc.layers = options.layers;
  loc.index.method = "exact";  // only its descriptors: no index built
  Matrix node_h = Localizer(*map, loc).MapDescriptors();
  const std::vector<bool> stuff = FlagLargeSegments(*map, options.stuff_area_fraction, options.stuff_width_fraction);
  auto out = Create(std::move(map), std::move(node_h), stuff, options.layers, build, options.retriangulate,
                    options.drop_stale, options.cross_session_min_inliers, options.cross_session_support);
  std::const_pointer_cast<NavigationMap>(out)->options_ = options;  // made here, not yet shared
  return out;
}

std::shared_ptr<const NavigationMap> NavigationMap::Create(std::shared_ptr<const TopologicalMap> map,
                                                           Matrix node_descriptors, const std::vector<bool>& stuff,
                                                           int layers, const std::optional<MapBuildOptions>& build,
                                                           bool retriangulate, bool drop_stale,
                                                           int cross_session_min_inliers, int cross_session_support) {
  Require(map != nullptr, "navigation map: no map");
  Require(map->NumNodes() > 0, "navigation map: the map has no nodes");
  Require(static_cast<std::size_t>(node_descriptors.rows()) == map->NumNodes(),
          "navigation map: node descriptor rows != map nodes");
  NavigationMapOptions declared;  // the declared ranges of layers and the cross-session filters (Describe)
  declared.layers = layers;
  declared.cross_session_min_inliers = cross_session_min_inliers;
  declared.cross_session_support = cross_session_support;
  RequireValid(declared, "navigation map");
  std::shared_ptr<NavigationMap> out(new NavigationMap());
  out->build_ = BuildOptionsOf(*map, build);
  out->node_descriptors_ = std::move(node_descriptors);
  out->stuff_ = stuff;
  out->dropped_stale_.assign(map->NumNodes(), false);
  std::vector<bool> left_out = stuff;
  if (drop_stale)
    for (const StaleNode& m : map->stale_nodes)
      if (m.node.value < left_out.size()) left_out[m.node.value] = out->dropped_stale_[m.node.value] = true;
  out->graph_ = PlanningGraphWithout(*map, left_out,
                                     retriangulate && out->build_.graph.intra_mode == IntraMode::kDelaunay);
  if (cross_session_min_inliers > 0 || cross_session_support > 0)
    KeepSupportedCrossSessionEdges(*map, &out->graph_, cross_session_min_inliers, cross_session_support);
  out->planner_ = std::make_unique<Planner>(out->graph_, PlanMode::kIntraDt);
  out->layers_ = layers;
  out->map_ = std::move(map);
  return out;
}

cv::Size NavigationMap::frame_size() const {
  if (map_->frames.empty()) return {};
  return {map_->frames.front().width, map_->frames.front().height};
}

NavigatorOptions::NavigatorOptions() {
  // The classical pipeline's settings (eval navigation, docs/navigation.md):
  // tuned on seeds 101-105 (easy split), the stall turn on seeds 101-108.
  continuous.match_threshold = 0.95f;
  discrete.match_threshold = 0.95f;
  continuous.track_radius = 10;
  continuous.tau = 6;
  continuous.stall_steps = 20;
  // Discrete arrival and recovery (issue 14), chosen on seeds 101-105
  // (easy split, 0.24 -> 0.66 with done_at_closest_goal_view), reported on
  // 1-10: "done" needs 2x the goal's closest map view and the view
  // localized within 1 frame hop of the goal's frame; lost for 10 frames,
  // plan again from where the view localizes.
  discrete.done_area_ratio = 2.0;
  discrete.done_frame_hops = 1;
  replan_lost_steps = 10;
}

bool NavigatorOptions::IsValid(std::string* error) const {
  // The declared ranges of every field (Describe, the controllers' too),
  // then the controllers' own rules.
  return fields::CheckRanges(*this, error) && continuous.IsValid(error) && discrete.IsValid(error);
}

namespace {

// Refuses `given` (the size of `what`) when its aspect ratio differs from
// the map frames' `map_size` by more than kMaxAspectMismatch.
void RequireMapAspect(cv::Size given, cv::Size map_size, const std::string& what) {
  if (map_size.empty() || given.empty()) return;
  const double aspect = static_cast<double>(given.width) / given.height;
  const double map_aspect = static_cast<double>(map_size.width) / map_size.height;
  if (std::abs(aspect / map_aspect - 1) <= Navigator::kMaxAspectMismatch) return;
  std::ostringstream m;
  m << std::fixed << std::setprecision(3) << "navigator: " << what << " is " << given.width << " x " << given.height
    << " (aspect " << aspect << ") but the map's frames are " << map_size.width << " x " << map_size.height << " ("
    << map_aspect
    << "); stretched, its segments would be misplaced: crop it to the map's aspect, or map with this camera";
  throw Error(m.str());
}

std::string Percent(double fraction) {
  std::ostringstream m;
  m << std::fixed << std::setprecision(1) << 100 * fraction << "%";
  return m.str();
}

std::string Number(double x) {
  std::ostringstream m;
  m << x;
  return m.str();
}

}  // namespace

void SetNavigatorOption(NavigatorOptions& options, const std::string& name, double value) {
  fields::SetByName(options, name, value, "controller option");
}

void SetNavigatorOption(NavigatorOptions& options, const std::string& name, const std::string& text) {
  fields::SetByName(options, name, text, "controller option");
}

std::vector<std::string> NavigatorOptionNames() {
  std::vector<std::string> names = fields::Names<NavigatorOptions>();
  std::sort(names.begin(), names.end());
  return names;
}

bool NavigationStep::Final() const {
  return command.state == ControlState::kDone || command.state == ControlState::kFailed ||
         command.state == ControlState::kStopped || command.state == ControlState::kIdle;
}

NodeId NodeOfFrameSegment(const TopologicalMap& map, std::uint32_t frame, std::uint32_t segment) {
  Require(frame < map.NumFrames(), "goal frame " + std::to_string(frame) + ": out of range (the map has " +
                                       std::to_string(map.NumFrames()) + " frames)");
  const auto [first, last] = map.FrameNodes(FrameId(frame));
  Require(std::size_t{first.value} + segment < last.value,
          "goal segment " + std::to_string(segment) + ": out of range (frame " + std::to_string(frame) + " has " +
              std::to_string(last.value - first.value) + " segments)");
  return NodeId(first.value + segment);
}

NodeId NodeOfText(const TopologicalMap& map, TextEncoder& encoder, const std::string& text,
                  const std::vector<bool>* exclude) {
  Require(map.clip.has_value(), "goal text \"" + text + "\": the map has no CLIP vectors (build it with --clip-model)");
  const Matrix e = encoder.Encode({text});
  Require(e.rows() == 1, "goal text: the text encoder returned no vector");
  const Vector v = e.row(0).transpose();
  const std::vector<NodeScore> best = RankNodes(map, v, 1, exclude);
  Require(!best.empty(), "goal text \"" + text + "\": the map has no eligible node");
  return best[0].node;
}

Navigator::Navigator(std::shared_ptr<const NavigationMap> map, const NavigatorOptions& options)
    : map_(std::move(map)), options_(options) {
  Require(map_ != nullptr, "navigator: no navigation map");
  RequireValid(options_, "invalid navigator options");
}

Navigator::~Navigator() = default;

std::string Navigator::UnreachableMessage(const std::vector<NodeId>& goals) const {
  const TopologicalMap& map = map_->map();
  const std::optional<NavigationMapOptions>& o = map_->options();
  std::string m = "navigator: no map node reaches the goal in the planning graph, so every step would fail";
  constexpr std::size_t kNamed = 3;
  bool stuff_named = false;
  for (std::size_t i = 0; i < goals.size() && i < kNamed; ++i) {
    const NodeId g = goals[i];
    const Node& n = map.nodes[g.value];
    const Frame& f = map.frames[n.frame.value];
    const Segment& seg = map.segments[g.value];
    m += "; goal node " + std::to_string(g.value) + " (frame " + std::to_string(n.frame.value) + ", segment " +
         std::to_string(n.segment_index) + ") ";
    const double area = static_cast<double>(seg.area) / std::max(1, f.width * f.height);
    const double width = static_cast<double>(seg.bbox.width) / std::max(1, f.width);
    if (map_->dropped_stale()[g.value]) {
      const StaleNode* mark = map.StaleMark(g);
      m += "is stale: session " + std::to_string(mark ? mark->stale_in_session : 0) +
           " saw its place without it, and drop_stale leaves stale nodes out of the planning graph (navigate "
           "--drop-stale false, the ROS node's ~drop_stale, Python NavigationMap(m, drop_stale=False) keeps them)";
    } else if (!map_->stuff()[g.value]) {
      m += "covers " + Percent(area) +
           " of its frame and is not stuff, but no path joins it to the rest of the map (when its neighbours "
           "are all stuff, whose edges the planning graph drops, retriangulate (navigate --retriangulate true) "
           "joins it to its frame's other objects)";
    } else if (o && area > o->stuff_area_fraction) {
      m += "is stuff: it covers " + Percent(area) + " of its frame, more than stuff_area_fraction " +
           Number(o->stuff_area_fraction) + ", and stuff (floor, walls) is left out of the planning graph";
      stuff_named = true;
    } else if (o && width > o->stuff_width_fraction) {
      m += "is stuff: its box spans " + Percent(width) + " of its frame's width, more than stuff_width_fraction " +
           Number(o->stuff_width_fraction) + ", and stuff (floor, walls) is left out of the planning graph";
      stuff_named = true;
    } else {
      m += "(" + Percent(area) + " of its frame) is flagged as stuff by the navigation map's own stuff flags, "
           "which leave it out of the planning graph";
    }
  }
  if (goals.size() > kNamed) m += "; and " + std::to_string(goals.size() - kNamed) + " more goal nodes";
  if (stuff_named)
    m += ". Choose a smaller segment (an object), or raise the stuff limit: stuff_area_fraction / "
         "stuff_width_fraction (navigate --stuff-area-fraction / --stuff-width-fraction, the ROS node's "
         "~stuff_area_fraction / ~stuff_width_fraction, Python NavigationMap(m, stuff_area_fraction=...))";
  return m;
}

void Navigator::SetGoal(const std::vector<NodeId>& goals, UnreachableGoal unreachable) {
  Require(!goals.empty(), "navigator: the goal set is empty");
  for (NodeId g : goals)
    Require(g.value < map_->map().NumNodes(), "navigator: goal node " + std::to_string(g.value) +
                                                  " out of range (the map has " +
                                                  std::to_string(map_->map().NumNodes()) + " nodes)");
  auto distances = std::make_unique<GoalDistances>(map_->planner(), goals);  // one search per goal
  // Reachable from anywhere but the goal set itself?
  bool cut_off = true;
  for (std::uint32_t n = 0; n < distances->size() && cut_off; ++n)
    if (!distances->IsGoal(NodeId(n)) && distances->Reachable(NodeId(n))) cut_off = false;
  // Refused before anything changes: the current goal stays.
  if (cut_off && unreachable == UnreachableGoal::kRefuse) throw Error(UnreachableMessage(goals));
  continuous_.reset();
  discrete_.reset();
  goals_ = goals;
  distances_ = std::move(distances);
  unreachable_ = cut_off;
  if (options_.mode == ControllerMode::kContinuous)
    continuous_.emplace(map_->map(), map_->node_descriptors(), *distances_, options_.continuous, &map_->stuff());
  has_goal_ = true;
  stopped_ = false;
  unlocalized_steps_ = 0;
  replans_ = 0;
  step_ = 0;
}

void Navigator::Stop() { stopped_ = true; }

const std::vector<NodeId>& Navigator::plan() const {
  static const std::vector<NodeId> kNone;
  return discrete_ ? discrete_->plan() : kNone;
}

NavigationStep Navigator::Final(ControlState state, StopReason reason) const {
  NavigationStep s;
  s.command.state = state;
  s.reason = reason;
  s.step = step_;
  return s;
}

NavigationStep Navigator::Step(const cv::Mat& image_bgr) {
  Require(!image_bgr.empty() && image_bgr.type() == CV_8UC3, "navigator: the image must be BGR 8-bit (CV_8UC3)");
  RequireMapAspect(image_bgr.size(), map_->frame_size(), "the image");
  if (HasOwnDescriptors(map_->map()))
    throw Error(DescriptorDimensionMessage("navigator", -1, static_cast<long>(map_->node_descriptors().cols()),
                                           map_->map(), "Navigator.step(masks, descriptors)"));
  if (!processor_) processor_ = std::make_unique<FrameProcessor>(map_->build_options());
  FrameObservation processed = processor_->ProcessImage(image_bgr, "", map_->frame_size());
  last_image_ = processed.image;  // shares the pixels
  last_observation_ = MakeObservation(std::move(processed), map_->build_options().graph, map_->layers());
  return Step(last_observation_);
}

bool Navigator::StartPlan(const Observation& observation, int lost_steps) {
  const float threshold = options_.start_threshold.value_or(options_.discrete.match_threshold);
  std::vector<NodeId> plan = PlanFromObservation(map_->map(), map_->node_descriptors(), map_->planner(),
                                                 observation, threshold, goals_);
  if (plan.empty()) return false;
  std::optional<NodeId> reference;
  if (options_.done_at_closest_goal_view)
    reference = ClosestGoalView(map_->map(), map_->planning_graph(), distances_->goal_flags(), plan.back());
  discrete_.emplace(map_->map(), map_->node_descriptors(), std::move(plan), options_.discrete, reference,
                    &map_->stuff(), lost_steps);
  return true;
}

void Navigator::RequireMatchable(const Observation& observation) const {
  const Matrix& rows = observation.MatchRows();
  Require(static_cast<std::size_t>(rows.rows()) == observation.segments.size(),
          "navigator: the observation has " + std::to_string(observation.segments.size()) + " segments but " +
              std::to_string(rows.rows()) + " descriptor rows (one per segment)");
  const Eigen::Index map_dim = map_->node_descriptors().cols();
  if (rows.rows() > 0 && rows.cols() != map_dim)
    throw Error(DescriptorDimensionMessage("navigator", static_cast<long>(rows.cols()), static_cast<long>(map_dim),
                                           map_->map(), "Navigator.step(masks, descriptors)"));
  RequireMapAspect(observation.image_size, map_->frame_size(), "the observation (its masks)");
}

NavigationStep Navigator::Step(const Observation& observation) {
  RequireMatchable(observation);
  if (!has_goal_) return Final(ControlState::kIdle, StopReason::kNoGoal);
  ++step_;
  if (stopped_) return Final(ControlState::kStopped, StopReason::kStopped);
  if (unreachable_) return Final(ControlState::kFailed, StopReason::kUnreachable);
  NavigationStep s;
  s.step = step_;
  if (options_.mode == ControllerMode::kDiscrete && !discrete_ && !StartPlan(observation)) {
    // Not localized, or no path from there: turn and retry.
    if (++unlocalized_steps_ > options_.max_unlocalized_steps)
      return Final(ControlState::kFailed, StopReason::kLostTooLong);
    s.command.state = ControlState::kLost;
    s.command.omega = options_.discrete.search_omega;
    return s;
  }
  // Discrete: every replan_lost_steps lost frames in a row, plan again from
  // where this view localizes (the controller keeps searching when it does
  // not). The new controller takes the lost count over, so max_lost_steps
  // still bounds the search, and a failed one is never replaced.
  if (discrete_ && !discrete_->finished() && options_.replan_lost_steps > 0) {
    const int lost = discrete_->lost_steps();
    if (lost > 0 && lost % options_.replan_lost_steps == 0 && StartPlan(observation, lost)) ++replans_;
  }
  s.command = continuous_ ? continuous_->Step(observation) : discrete_->Step(observation);
  switch (s.command.state) {
    case ControlState::kDone: s.reason = StopReason::kGoalReached; break;
    case ControlState::kFailed:
      s.reason = continuous_ ? StopReason::kSearchExhausted : StopReason::kLostTooLong;
      break;
    default: break;
  }
  if (s.command.state == ControlState::kDone || s.command.state == ControlState::kFailed) {
    s.command.v = 0;
    s.command.omega = 0;
  }
  if (continuous_) {
    s.path_length = s.command.min_path_length;
  } else if (s.command.target && distances_->Reachable(*s.command.target)) {
    s.path_length = distances_->At(*s.command.target);
  }
  if (s.command.target) s.target_frame = map_->map().nodes.at(s.command.target->value).frame;
  return s;
}

}  // namespace robohop::navigation
