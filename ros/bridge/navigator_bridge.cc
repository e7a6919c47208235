// The robohop_navigator node's ROS-free core: a Navigator, image
// conversion and the image-timeout stop (navigator_bridge.h).
#include "bridge/navigator_bridge.h"

#include <chrono>
#include <cmath>
#include <functional>

#include <fmt/format.h>

#include "robohop/mapping/map_clip.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/navigation/navigator.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw_navigation.h"

namespace robohop::ros_bridge {

namespace {

using Setter = std::function<void(nav::NavigatorOptions&, double)>;

// One entry per controller option a node parameter may set; the ranges
// stay in the options' IsValid.
const std::map<std::string, Setter>& OptionTable() {
  static const std::map<std::string, Setter> table = [] {
    std::map<std::string, Setter> t;
#define ROBOHOP_REAL(group, field) \
  t[#group "." #field] = [](nav::NavigatorOptions& o, double x) { o.group.field = static_cast<decltype(o.group.field)>(x); };
#define ROBOHOP_INT(group, field)                                                                  \
  t[#group "." #field] = [](nav::NavigatorOptions& o, double x) {                                  \
    Require(std::floor(x) == x && std::abs(x) < 2e9, #group "." #field ": an integer is expected"); \
    o.group.field = static_cast<int>(x);                                                           \
  };
    ROBOHOP_REAL(continuous, match_threshold) ROBOHOP_INT(continuous, submap_radius)
    ROBOHOP_INT(continuous, track_radius) ROBOHOP_REAL(continuous, tau) ROBOHOP_REAL(continuous, gain)
    ROBOHOP_REAL(continuous, max_omega) ROBOHOP_REAL(continuous, forward_speed)
    ROBOHOP_REAL(continuous, search_omega) ROBOHOP_INT(continuous, max_search_steps)
    ROBOHOP_REAL(continuous, goal_area_fraction) ROBOHOP_REAL(continuous, goal_max_offset)
    ROBOHOP_REAL(discrete, match_threshold) ROBOHOP_REAL(discrete, forward_speed) ROBOHOP_REAL(discrete, kp)
    ROBOHOP_REAL(discrete, ki) ROBOHOP_REAL(discrete, kd) ROBOHOP_REAL(discrete, max_omega)
    ROBOHOP_REAL(discrete, search_omega) ROBOHOP_INT(discrete, max_lost_steps)
    ROBOHOP_REAL(discrete, hop_area_ratio) ROBOHOP_REAL(discrete, done_max_offset)
    ROBOHOP_REAL(discrete, done_area_ratio) ROBOHOP_INT(discrete, done_frames) ROBOHOP_INT(discrete, lookahead)
    ROBOHOP_INT(discrete, done_frame_hops) ROBOHOP_INT(discrete, verify_frame_hops)
    ROBOHOP_INT(discrete, goal_align_min_matches)
#undef ROBOHOP_REAL
#undef ROBOHOP_INT
    t["navigator.max_unlocalized_steps"] = [](nav::NavigatorOptions& o, double x) {
      Require(std::floor(x) == x && std::abs(x) < 2e9, "navigator.max_unlocalized_steps: an integer is expected");
      o.max_unlocalized_steps = static_cast<int>(x);
    };
    t["navigator.replan_lost_steps"] = [](nav::NavigatorOptions& o, double x) {
      Require(std::floor(x) == x && std::abs(x) < 2e9, "navigator.replan_lost_steps: an integer is expected");
      o.replan_lost_steps = static_cast<int>(x);
    };
    t["navigator.done_at_closest_goal_view"] = [](nav::NavigatorOptions& o, double x) {
      Require(x == 0 || x == 1, "navigator.done_at_closest_goal_view: 0 or 1 is expected");
      o.done_at_closest_goal_view = x == 1;
    };
    return t;
  }();
  return table;
}

// The Navigator options the bridge options describe; throws naming the
// option at fault.
nav::NavigatorOptions NavigatorOptionsOf(const NavigatorBridgeOptions& o) {
  nav::NavigatorOptions n;
  n.mode = nav::ParseControllerMode(o.mode, "mode");
  for (const auto& [name, value] : o.controller) {
    const auto it = OptionTable().find(name);
    Require(it != OptionTable().end(), "unknown controller option '" + name + "'");
    Require(std::isfinite(value), name + ": not a finite number");
    it->second(n, value);
  }
  RequireValid(n, "invalid controller options");
  return n;
}

double Seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

bool NavigatorBridgeOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (mode != "continuous" && mode != "discrete") return fail("mode must be continuous or discrete, not '" + mode + "'");
  if (layers < 0 || layers > 8) return fail("layers must be in [0, 8]");
  if (!(image_timeout_s > 0 && image_timeout_s <= 3600)) return fail("image_timeout_s must be in (0, 3600]");
  try {
    NavigatorOptionsOf(*this);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return true;
}

std::vector<std::string> ControllerOptionNames() {
  std::vector<std::string> names;
  for (const auto& [name, setter] : OptionTable()) names.push_back(name);
  return names;
}

struct NavigatorBridge::Impl {
  NavigatorBridgeOptions options;
  nav::NavigatorOptions navigator_options;
  nav::NavigationMapOptions map_options;
  std::string map_path;
  std::unique_ptr<nav::Navigator> navigator;
  NavigatorStatus status;
  nav::Command last_command;
  bool active = false;        // a goal is set and the Navigator has not finished
  double last_image_s = 0;    // when the last image (or the goal) came
  bool timed_out = false;

  void Require_map() const { Require(navigator != nullptr, "no map loaded (call the load_map service or set ~map)"); }

  std::vector<std::uint32_t> Goal(const std::vector<NodeId>& goals) {
    navigator->SetGoal(goals);  // throws on an empty set or an id out of range
    status = NavigatorStatus{};
    status.map = map_path;
    status.state = "idle";
    status.reason = "waiting for an image";
    for (const NodeId n : goals) status.goals.push_back(n.value);
    active = true;
    timed_out = false;
    last_image_s = std::numeric_limits<double>::quiet_NaN();  // the clock of the next call
    return status.goals;
  }
};

NavigatorBridge::NavigatorBridge(const NavigatorBridgeOptions& options) : impl_(std::make_unique<Impl>()) {
  RequireValid(options, "invalid navigator options");
  impl_->options = options;
  impl_->navigator_options = NavigatorOptionsOf(options);
  impl_->map_options.layers = options.layers;
  impl_->status.reason = "no map";
}

NavigatorBridge::~NavigatorBridge() = default;

std::string NavigatorBridge::LoadMap(const std::string& path) {
  // Everything is built aside and swapped in only when it all worked.
  auto map = std::make_shared<const TopologicalMap>(robohop::LoadMap(path));
  Require(map->NumNodes() > 0, path + ": the map has no nodes");
  auto navigator = std::make_unique<nav::Navigator>(nav::NavigationMap::Create(map, impl_->map_options),
                                                    impl_->navigator_options);
  impl_->navigator = std::move(navigator);
  impl_->map_path = path;
  impl_->active = false;
  impl_->status = NavigatorStatus{};
  impl_->status.map = path;
  impl_->last_command = nav::Command{};
  return fmt::format("{}: {} frames, {} nodes", path, map->NumFrames(), map->NumNodes());
}

bool NavigatorBridge::has_map() const { return impl_->navigator != nullptr; }

std::vector<std::uint32_t> NavigatorBridge::SetGoalNodes(const std::vector<std::uint32_t>& nodes) {
  impl_->Require_map();
  Require(!nodes.empty(), "no goal node given");
  const std::size_t n = impl_->navigator->map().map().NumNodes();
  std::vector<NodeId> goals;
  for (const std::uint32_t id : nodes) {
    Require(id < n, "goal node " + std::to_string(id) + " does not exist (the map has " + std::to_string(n) +
                        " nodes, 0 to " + std::to_string(n - 1) + ")");
    goals.push_back(NodeId(id));
  }
  return impl_->Goal(goals);
}

std::vector<std::uint32_t> NavigatorBridge::SetGoalFrameSegment(std::uint32_t frame, std::uint32_t segment) {
  impl_->Require_map();
  return impl_->Goal({nav::NodeOfFrameSegment(impl_->navigator->map().map(), frame, segment)});
}

std::vector<std::uint32_t> NavigatorBridge::SetGoalText(const std::string& text) {
  impl_->Require_map();
  Require(!text.empty(), "empty goal text");
  const TopologicalMap& map = impl_->navigator->map().map();
  MapClip clip = OpenMapClip(map, impl_->map_path, impl_->options.clip_model, impl_->options.device, false);
  return impl_->Goal({nav::NodeOfText(map, *clip.encoder, text, clip.stuff.empty() ? nullptr : &clip.stuff)});
}

void NavigatorBridge::Stop() {
  if (impl_->navigator) impl_->navigator->Stop();
  impl_->active = false;
  impl_->status.state = "stopped";
  impl_->status.reason = "stopped";
  impl_->status.final = true;
}

BridgeCommand NavigatorBridge::OnImage(const cv::Mat& bgr, double now_s) {
  Impl& d = *impl_;
  d.last_image_s = now_s;
  d.timed_out = false;
  BridgeCommand out;
  if (!d.navigator) {
    d.status.state = "idle";
    d.status.reason = "no map";
    out.status = d.status;
    return out;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const nav::NavigationStep s = d.navigator->Step(bgr);
  const double step_s = Seconds(std::chrono::steady_clock::now() - t0);
  d.last_command = s.command;
  NavigatorStatus& st = d.status;
  st.state = nav::ControlStateName(s.command.state);
  st.reason = nav::StopReasonName(s.reason);
  st.localized_frame = -1;
  if (s.command.localized_frame) st.localized_frame = static_cast<int>(s.command.localized_frame->value);
  else if (s.command.target) st.localized_frame = static_cast<int>(d.navigator->map().map().nodes[s.command.target->value].frame.value);
  st.matches = static_cast<int>(s.command.matches.size());
  st.path_length = s.path_length;
  st.step = s.step;
  st.final = s.Final();
  st.step_time_s = step_s;
  if (st.final) d.active = false;
  out.v = s.command.v;
  out.omega = s.command.omega;
  out.status = st;
  return out;
}

std::optional<BridgeCommand> NavigatorBridge::CheckImageTimeout(double now_s) {
  Impl& d = *impl_;
  if (!d.active) return std::nullopt;
  if (std::isnan(d.last_image_s)) d.last_image_s = now_s;  // the goal's time, on this clock
  if (now_s - d.last_image_s < d.options.image_timeout_s) return std::nullopt;
  d.timed_out = true;
  d.status.state = "timeout";
  d.status.reason = fmt::format("no image for {:.2f} s", now_s - d.last_image_s);
  BridgeCommand out;
  out.status = d.status;
  return out;
}

cv::Mat NavigatorBridge::Annotated() const {
  const Impl& d = *impl_;
  if (!d.navigator || d.navigator->last_image().empty()) return {};
  const nav::GoalDistances* g = d.navigator->goal_distances();
  return DrawNavigationFrame(d.navigator->last_image(), d.navigator->last_observation(), d.last_command,
                             g ? g->MaxFinite() : 1, d.navigator->goals());
}

const NavigatorStatus& NavigatorBridge::status() const { return impl_->status; }
const NavigatorBridgeOptions& NavigatorBridge::options() const { return impl_->options; }

cv::Mat ImageFromRaw(const std::string& encoding, std::uint32_t width, std::uint32_t height, std::size_t step,
                     const std::uint8_t* data, std::size_t size, const std::string& what) {
  return RawImageToBgr(encoding, width, height, step, data, size, what);
}

cv::Mat ImageFromCompressed(const std::vector<std::uint8_t>& data, const std::string& what) {
  return DecodeImage(data, what);
}

}  // namespace robohop::ros_bridge
