// The ROS-free core of the robohop_navigator node: everything the node does
// between "an image arrived" and "publish this Twist", with no ROS type in
// sight, so that the ROS 1 node (ros/nodes/navigator_node.cc) and a ROS 2
// port are thin adapters over the same calls (docs/ROS.md says exactly what
// a port needs). It holds no navigation logic of its own: it owns one
// navigation::Navigator (src/robohop/navigation/navigator.h), converts images,
// names states, and adds the one safety rule the Navigator cannot know
// about: no image within image_timeout_s gives a zero command.
//
// This header is C++17 and includes only the standard library and OpenCV
// core: ROS 1's generated headers do not compile as C++20, robohop does.
// Not thread-safe: call it from one thread (the node's spinner).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop::ros_bridge {

struct NavigatorBridgeOptions {
  std::string mode = "continuous";  // "continuous" or "discrete"
  // navigation::NavigationMapOptions by name (NavigationMapOptionNames(): layers,
  // stuff_area_fraction, stuff_width_fraction, retriangulate, drop_stale; parameters
  // ~layers, ...); unset ones keep their defaults, the ranges are its IsValid.
  std::map<std::string, double> navigation_map;
  // Safety: a zero command when no image arrived for this long while a
  // goal is active (s), (0, 3600].
  double image_timeout_s = 1.0;
  // Controller options by name, "continuous.<field>" or "discrete.<field>"
  // (ControllerOptionNames()); their ranges are the controllers' IsValid.
  std::map<std::string, double> controller;
  std::string clip_model;  // CLIP folder for text goals ("" = the map's)
  // The device of the CLIP text encoder, a name of robohop::Device
  // (core/device.h: cpu, cuda; this header is C++17 and holds the name).
  std::string device = "cpu";
  // Throws nothing; names the field at fault.
  bool IsValid(std::string* error) const;
};

// Every name NavigatorBridgeOptions::controller accepts.
std::vector<std::string> ControllerOptionNames();
// Every name NavigatorBridgeOptions::navigation_map accepts.
std::vector<std::string> NavigationMapOptionNames();
// The node's private parameter of an option name: "continuous.tau" ->
// "continuous/tau", "layers" -> "layers" (~continuous/tau, ~layers).
std::string ParameterName(const std::string& option);

// What the status topic carries.
struct NavigatorStatus {
  std::string state = "idle";  // lost, track, hop, search, move, done, failed, stopped, idle, timeout
  std::string reason = "no goal";  // why the command is zero ("none" while driving)
  // The map frame localized in, -1 none: the continuous vote, in discrete
  // mode the tracked plan node's frame (report::NavigationStepReport).
  int localized_frame = -1;
  // Its session (an index into the map's sessions: 0 on a one-session map,
  // -1 none), with the session's stable id and name (a merged map, issue 26).
  int localized_session = -1;
  std::string localized_session_id, localized_session_name;
  int matches = 0;
  int path_length = -1;            // hops left, -1 unknown
  std::uint64_t step = 0;          // frames since the goal was set
  bool final = false;              // zero from now on until a new goal
  double step_time_s = 0;          // the Navigator's own time for this frame
  std::string map;                 // the map file in use ("" none)
  std::vector<std::uint32_t> goals;
};

struct BridgeCommand {
  double v = 0, omega = 0;  // m/s, rad/s (counter-clockwise positive)
  NavigatorStatus status;
};

class NavigatorBridge {
 public:
  // Throws robohop::Error (a std::runtime_error) on invalid options.
  explicit NavigatorBridge(const NavigatorBridgeOptions& options);
  ~NavigatorBridge();
  NavigatorBridge(const NavigatorBridge&) = delete;
  NavigatorBridge& operator=(const NavigatorBridge&) = delete;

  // Loads a map file; on any error throws with the map's message and keeps
  // the previous map (and goal). A new map clears the goal. Returns a
  // one-line summary (frames, nodes; on a merged map its sessions and
  // cross-session edges).
  std::string LoadMap(const std::string& path);
  bool has_map() const;

  // Goals; each throws (naming the node id, frame, segment or text) without
  // changing the current goal. They return the goal node ids set. A goal no
  // map node reaches (e.g. stuff, left out of the planning graph) is
  // refused with the Navigator's reason (node, area, rule, option).
  std::vector<std::uint32_t> SetGoalNodes(const std::vector<std::uint32_t>& nodes);
  std::vector<std::uint32_t> SetGoalFrameSegment(std::uint32_t frame, std::uint32_t segment);
  std::vector<std::uint32_t> SetGoalText(const std::string& text);
  void Stop();

  // One camera frame (BGR 8-bit, any size) received at now_s (any clock,
  // seconds): the Navigator's step.
  BridgeCommand OnImage(const cv::Mat& bgr, double now_s);
  // Called periodically: a zero command (state "timeout") when a goal is
  // active and no image arrived within image_timeout_s of now_s (since the
  // last image, or the goal); none otherwise.
  std::optional<BridgeCommand> CheckImageTimeout(double now_s);
  // The last frame with its matches coloured by path length and the goal
  // ringed (empty before the first frame).
  cv::Mat Annotated() const;
  const NavigatorStatus& status() const;
  const NavigatorBridgeOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// sensor_msgs/Image data to BGR 8-bit (RawImageToBgr in core/image_io.h:
// bgr8, rgb8, bgra8, rgba8, mono8, mono16); throws naming `what`, the
// encoding or the sizes.
cv::Mat ImageFromRaw(const std::string& encoding, std::uint32_t width, std::uint32_t height, std::size_t step,
                     const std::uint8_t* data, std::size_t size, const std::string& what);
// sensor_msgs/CompressedImage data (JPEG, PNG, ...) to BGR 8-bit; throws
// naming `what` (e.g. the topic).
cv::Mat ImageFromCompressed(const std::vector<std::uint8_t>& data, const std::string& what);

}  // namespace robohop::ros_bridge
