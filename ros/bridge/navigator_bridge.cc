// The robohop_navigator node's ROS-free core: a Navigator, image
// conversion and the image-timeout stop (navigator_bridge.h).
#include "bridge/navigator_bridge.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "robohop/mapping/map_clip.h"
#include "robohop/core/device.h"
#include "robohop/core/error.h"
#include "robohop/core/fields.h"
#include "robohop/core/image_io.h"
#include "robohop/navigation/navigator.h"
#include "robohop/report/report.h"
#include "robohop/storage/map_store.h"
#include "robohop/visualization/draw_navigation.h"

namespace robohop::ros_bridge {

namespace {

// The Navigator options the bridge options describe; throws naming the
// option at fault.
navigation::NavigatorOptions NavigatorOptionsOf(const NavigatorBridgeOptions& o) {
  navigation::NavigatorOptions n;
  n.mode = navigation::ParseControllerMode(o.mode, "mode");
  for (const auto& [name, value] : o.controller) navigation::SetNavigatorOption(n, name, value);
  RequireValid(n, "invalid controller options");
  return n;
}

// The navigation map options the bridge options describe; throws naming
// the option at fault.
navigation::NavigationMapOptions NavigationMapOptionsOf(const NavigatorBridgeOptions& o) {
  navigation::NavigationMapOptions m;
  for (const auto& [name, value] : o.navigation_map) fields::SetByName(m, name, value, "navigation map option");
  RequireValid(m, "invalid navigation map options");
  return m;
}

double Seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

bool NavigatorBridgeOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (mode != "continuous" && mode != "discrete") return fail("mode must be continuous or discrete, not '" + mode + "'");
  if (!(image_timeout_s > 0 && image_timeout_s <= 3600)) return fail("image_timeout_s must be in (0, 3600]");
  try {
    fields::ParseEnum<Device>(device, "device");
    NavigatorOptionsOf(*this);
    NavigationMapOptionsOf(*this);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return true;
}

std::vector<std::string> ControllerOptionNames() { return navigation::NavigatorOptionNames(); }

std::vector<std::string> NavigationMapOptionNames() { return fields::Names<navigation::NavigationMapOptions>(); }

std::string ParameterName(const std::string& option) {
  std::string param = option;
  for (char& c : param)
    if (c == '.') c = '/';
  return param;
}

struct NavigatorBridge::Impl {
  NavigatorBridgeOptions options;
  navigation::NavigatorOptions navigator_options;
  navigation::NavigationMapOptions map_options;
  std::string map_path;
  std::unique_ptr<navigation::Navigator> navigator;
  NavigatorStatus status;
  navigation::Command last_command;
  bool active = false;        // a goal is set and the Navigator has not finished
  double last_image_s = 0;    // when the last image (or the goal) came
  bool timed_out = false;

  void Require_map() const { Require(navigator != nullptr, "no map loaded (call the load_map service or set ~map)"); }

  std::vector<std::uint32_t> Goal(const std::vector<NodeId>& goals) {
    navigator->SetGoal(goals);  // throws on an empty set, an id out of range, a goal no node reaches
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
  impl_->map_options = NavigationMapOptionsOf(options);
  impl_->status.reason = "no map";
}

NavigatorBridge::~NavigatorBridge() = default;

std::string NavigatorBridge::LoadMap(const std::string& path) {
  // Everything is built aside and swapped in only when it all worked.
  auto map = std::make_shared<const TopologicalMap>(robohop::LoadMap(path));
  Require(map->NumNodes() > 0, path + ": the map has no nodes");
  auto navigator = std::make_unique<navigation::Navigator>(navigation::NavigationMap::Create(map, impl_->map_options),
                                                    impl_->navigator_options);
  impl_->navigator = std::move(navigator);
  impl_->map_path = path;
  impl_->active = false;
  impl_->status = NavigatorStatus{};
  impl_->status.map = path;
  impl_->last_command = navigation::Command{};
  std::string summary = fmt::format("{}: {} frames, {} nodes", path, map->NumFrames(), map->NumNodes());
  if (map->NumSessions() > 1) {
    std::string names;
    for (std::uint32_t s = 0; s < map->NumSessions(); ++s)
      names += fmt::format("{}{}", s ? ", " : "", map->sessions[s].name.empty() ? map->SessionId(s)
                                                                               : map->sessions[s].name);
    summary += fmt::format(", {} sessions ({}), {} cross-session edges", map->NumSessions(), names,
                           map->CountEdges(EdgeType::kCrossSession));
  }
  return summary;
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
  return impl_->Goal({navigation::NodeOfFrameSegment(impl_->navigator->map().map(), frame, segment)});
}

std::vector<std::uint32_t> NavigatorBridge::SetGoalText(const std::string& text) {
  impl_->Require_map();
  Require(!text.empty(), "empty goal text");
  const TopologicalMap& map = impl_->navigator->map().map();
  MapClip clip = OpenMapClip(map, impl_->map_path, impl_->options.clip_model,
                             fields::ParseEnum<Device>(impl_->options.device, "device"), false);
  return impl_->Goal({navigation::NodeOfText(map, *clip.encoder, text, clip.stuff.empty() ? nullptr : &clip.stuff)});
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
  const navigation::NavigationStep s = d.navigator->Step(bgr);
  const double step_s = Seconds(std::chrono::steady_clock::now() - t0);
  d.last_command = s.command;
  // The status is the report module's typed step (the fields navigate
  // --json prints, by the same rules).
  const report::NavigationStepReport r = report::ReportNavigationStep(s, &d.navigator->map().map());
  NavigatorStatus& st = d.status;
  st.state = r.state;
  st.reason = r.reason;
  st.localized_frame = r.localized_frame ? static_cast<int>(*r.localized_frame) : -1;
  const TopologicalMap& map = d.navigator->map().map();
  if (r.localized_frame && *r.localized_frame < map.NumFrames()) {
    const std::uint32_t session = map.frames[*r.localized_frame].session;
    st.localized_session = static_cast<int>(session);
    st.localized_session_id = map.SessionId(session);
    st.localized_session_name = session < map.sessions.size() ? map.sessions[session].name : std::string();
  } else {
    st.localized_session = -1;
    st.localized_session_id.clear();
    st.localized_session_name.clear();
  }
  st.matches = static_cast<int>(r.matches);
  st.path_length = r.path_length;
  st.step = r.step;
  st.final = r.final;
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
  const navigation::GoalDistances* g = d.navigator->goal_distances();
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
