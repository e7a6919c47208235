// The closed loop of RoboHop navigation (Sec. III-C to III-E) behind one
// API: localize, plan and control, one command per observation. Every
// front end (the CLI's `navigate`, `eval navigation`, `eval yaw`, Python,
// ROS) drives a robot through a Navigator; none re-implements the loop.
//
//   auto nav_map = navigation::NavigationMap::Create(std::make_shared<TopologicalMap>(LoadMap(path)));
//   navigation::Navigator navigator(nav_map, navigation::NavigatorOptions{});
//   navigator.SetGoal({goal_node});
//   while (robot.ok()) {
//     const navigation::NavigationStep s = navigator.Step(robot.Image());  // BGR
//     robot.Drive(s.command.v, s.command.omega);                    // m/s, rad/s
//     if (s.Final()) break;                                         // done or failed (reason says why)
//   }
//
// A NavigationMap holds what a map needs once (aggregated node
// descriptors, the stuff-free planning graph and its planner, the map's
// processing options); it is immutable and may be shared by any number of
// Navigators on any threads. A Navigator holds one episode's state (goal
// path lengths, the controller) and is not thread-safe.
//
// Safety: SetGoal refuses a goal that no map node can reach (e.g. a
// segment so large it is stuff, left out of the planning graph), naming
// the node, why and the option. The command is zero (v = omega = 0) and the
// state final when the goal is reached (kDone), when it cannot be reached
// from anywhere in the map and was accepted anyway (kFailed, kUnreachable;
// UnreachableGoal::kAccept), when the robot was lost longer than the
// options allow (kFailed, kLostTooLong / kSearchExhausted), after Stop()
// (kStopped) and while no goal is set (kIdle).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/navigation/command.h"
#include "robohop/navigation/continuous_controller.h"
#include "robohop/navigation/discrete_controller.h"
#include "robohop/navigation/goal_distances.h"
#include "robohop/navigation/observation.h"
#include "robohop/planning/planner.h"

namespace robohop {
class TextEncoder;
}

namespace robohop::navigation {

enum class ControllerMode { kContinuous, kDiscrete };
// Its names, once (core/fields.h).
inline constexpr fields::EnumName<ControllerMode> kControllerModeNames[] = {
    {ControllerMode::kContinuous, "continuous"}, {ControllerMode::kDiscrete, "discrete"}};
constexpr std::span<const fields::EnumName<ControllerMode>> EnumNames(ControllerMode) { return kControllerModeNames; }
const char* ControllerModeName(ControllerMode mode);  // "continuous" / "discrete"
// Throws robohop::Error naming `option` for anything else.
ControllerMode ParseControllerMode(const std::string& name, const std::string& option = "--mode");

// Why the Navigator gives a zero command (kNone while it drives).
enum class StopReason {
  kNone,
  kNoGoal,           // no goal set yet (state kIdle)
  kGoalReached,      // the controller reached the goal (kDone)
  kUnreachable,      // no map node outside the goal set reaches the goal (kFailed; only after
                     // SetGoal(goals, UnreachableGoal::kAccept): SetGoal refuses it otherwise)
  kLostTooLong,      // discrete: not localized / plan node not seen for too many frames (kFailed)
  kSearchExhausted,  // continuous: too few matches for too many frames (kFailed)
  kStopped,          // Stop() was called (kStopped)
};
const char* StopReasonName(StopReason reason);  // "none", "no goal", "goal reached", ...

// How a NavigationMap is made from a map.
struct NavigationMapOptions {
  // Eq. 2 aggregation layers of the map's node descriptors and of every
  // observation, [0, 8].
  int layers = 2;
  // Nodes covering more than this fraction of their image, or whose box is
  // wider than this fraction of it, are stuff (floor, walls): isolated in
  // the planning graph (FlagLargeSegments). (0, 1] each.
  double stuff_area_fraction = 0.1;
  double stuff_width_fraction = 0.6;
  // The planning graph's intra-image edges: the map's own with stuff's
  // edges dropped (false), which cuts off an object whose neighbours were
  // all stuff, or each frame's Delaunay triangulation of its nodes other
  // than stuff (true; the paper's graph when stuff is removed first;
  // PlanningGraphWithout). Maps built with complete intra edges keep them
  // either way. Off by default: on real panoramas it changed no result
  // beyond one trial in 20, and in the simulator it lost a little on the
  // choosing seeds (docs/navigation.md).
  bool retriangulate = false;
  // Multi-session maps: leave the nodes marked stale (TopologicalMap::
  // stale_nodes: an older session saw them, a newer one saw their place
  // without them; sessions/stale.h) out of the planning graph, as stuff.
  // A map without marks plans the same either way. On by default: chosen
  // in the simulator on seeds 101+ (eval navigation --change,
  // docs/navigation.md).
  bool drop_stale = true;
  // Multi-session maps: the cross-session edges the planning graph keeps
  // (they cost 0, so one false edge shortcuts every path length through
  // it): those whose frame pair rests on at least `cross_session_min_inliers`
  // verified matches (Edge::inliers), and with `cross_session_support` > 0
  // only those whose frame pair has a neighbour: another linked frame pair
  // within that many frames in both sessions (traversals of one place link
  // runs of frames; a false pair stands alone). 0, 0: every edge. A
  // support of 1 chosen in the simulator on seeds 101-109 (false links
  // between frames > 1.5 m apart: 116 -> 69 and 185 -> 44 on seeds 101,
  // 102, true ones kept; docs/navigation.md, "Change"); a map of one
  // session has no cross-session edges, so it plans the same either way.
  int cross_session_min_inliers = 0;
  int cross_session_support = 1;

  // Each field once (core/fields.h): CLI flags --layers,
  // --stuff-area-fraction, ...; Python NavigationMap(...) keywords; ROS
  // parameters ~layers, ...; the JSON echoes.
  template <class V>
  void Describe(V& v) {
    v(layers, {.name = "layers", .range = fields::In(0, 8), .doc = "Eq. 2 aggregation layers of node descriptors"});
    v(stuff_area_fraction, {.name = "stuff_area_fraction", .range = fields::OpenClosed(0, 1), .unit = "of the image",
                            .doc = "nodes covering more are stuff, left out of the planning graph"});
    v(stuff_width_fraction, {.name = "stuff_width_fraction", .range = fields::OpenClosed(0, 1), .unit = "of the width",
                             .doc = "nodes whose box is wider are stuff"});
    v(retriangulate, {.name = "retriangulate",
                      .doc = "planning graph: triangulate each frame's non-stuff nodes anew (else drop stuff's edges)"});
    v(drop_stale, {.name = "drop_stale",
                   .doc = "planning graph: leave out the nodes a newer session marked stale (multi-session maps)"});
    v(cross_session_min_inliers, {.name = "cross_session_min_inliers", .range = fields::In(0, 100000),
                                  .unit = "matches",
                                  .doc = "planning graph: keep the cross-session edges whose frame pair rests on at "
                                         "least this many verified matches"});
    v(cross_session_support, {.name = "cross_session_support", .range = fields::In(0, 1000), .unit = "frames",
                              .doc = "planning graph: keep a cross-session edge only when another linked frame pair "
                                     "lies within this many frames in both sessions (0: off)"});
  }
  bool IsValid(std::string* error) const;
};

class NavigationMap {
 public:
  // Node descriptors aggregated over `options.layers` (the Localizer's),
  // planning graph without large segments (Intra-DT), processing options
  // from the map's build options (its file), or `build` when given. Throws
  // robohop::Error on an empty map or invalid options.
  static std::shared_ptr<const NavigationMap> Create(std::shared_ptr<const TopologicalMap> map,
                                                     const NavigationMapOptions& options = {},
                                                     const std::optional<MapBuildOptions>& build = {});
  // With the caller's node descriptors (NumNodes rows, normalized) and stuff
  // flags (one per node; e.g. ground-truth instances).
  // `retriangulate`, `drop_stale` and `cross_session_*` as NavigationMapOptions'.
  static std::shared_ptr<const NavigationMap> Create(std::shared_ptr<const TopologicalMap> map,
                                                     Matrix node_descriptors, const std::vector<bool>& stuff,
                                                     int layers, const std::optional<MapBuildOptions>& build = {},
                                                     bool retriangulate = NavigationMapOptions{}.retriangulate,
                                                     bool drop_stale = NavigationMapOptions{}.drop_stale,
                                                     int cross_session_min_inliers =
                                                         NavigationMapOptions{}.cross_session_min_inliers,
                                                     int cross_session_support =
                                                         NavigationMapOptions{}.cross_session_support);

  const TopologicalMap& map() const { return *map_; }
  const std::shared_ptr<const TopologicalMap>& shared_map() const { return map_; }
  const Matrix& node_descriptors() const { return node_descriptors_; }
  const TopologicalMap& planning_graph() const { return graph_; }
  const Planner& planner() const { return *planner_; }
  const std::vector<bool>& stuff() const { return stuff_; }
  // The nodes left out of the planning graph for being stale (drop_stale;
  // all false otherwise), one flag per node.
  const std::vector<bool>& dropped_stale() const { return dropped_stale_; }
  const MapBuildOptions& build_options() const { return build_; }
  int layers() const { return layers_; }
  cv::Size frame_size() const;  // the map's processing size (its first frame)
  // The options it was made with (which fix the stuff rule); none when made
  // with the caller's descriptors and stuff flags.
  const std::optional<NavigationMapOptions>& options() const { return options_; }

 private:
  NavigationMap() = default;
  std::shared_ptr<const TopologicalMap> map_;
  Matrix node_descriptors_;
  std::vector<bool> stuff_;
  std::vector<bool> dropped_stale_;
  TopologicalMap graph_;  // nodes and edges only
  std::unique_ptr<Planner> planner_;
  MapBuildOptions build_;
  int layers_ = 2;
  std::optional<NavigationMapOptions> options_;
};

struct NavigatorOptions {
  ControllerMode mode = ControllerMode::kContinuous;
  // Controller settings; the defaults are the classical pipeline's, tuned in
  // the simulator on seeds 101-108 (docs/navigation.md).
  ContinuousOptions continuous;
  DiscreteOptions discrete;
  // Discrete mode: similarity a segment needs to vote for the frame the plan
  // starts from; none = discrete.match_threshold. [-1, 1].
  std::optional<float> start_threshold;
  // Discrete mode: frames in a row without a plan (not localized, or no path
  // from the localized frame), rotating at discrete.search_omega, before
  // failing with kLostTooLong. [1, 1e6]; 80 is two full turns at the
  // defaults (0.8 rad/s, 0.2 s per frame).
  int max_unlocalized_steps = 80;
  // Discrete mode: judge "done" (done_area_ratio) against the closest view
  // of the goal on the last plan node's segment track (ClosestGoalView)
  // instead of that node, the goal's farthest view the search reached first.
  bool done_at_closest_goal_view = true;
  // Discrete mode: after this many frames in a row in which the controller
  // is lost (its plan node not seen), localize the view and plan again from
  // there; 0 = never (the paper: search until max_lost_steps). [0, 1e6].
  int replan_lost_steps = 0;

  // Each field once (core/fields.h), the controllers' as groups
  // "continuous.<field>" and "discrete.<field>", this struct's as
  // "navigator.<field>" (SetNavigatorOption's names). `mode` is each front
  // end's own --mode / mode= / ~mode.
  template <class V>
  void Describe(V& v) {
    v.Group("continuous", continuous);
    v.Group("discrete", discrete);
    Own own{this};
    v.Group("navigator", own);
  }
  // The fields of this struct itself, as a group of references (Describe's
  // "navigator.<field>").
  struct Own {
    NavigatorOptions* o;
    template <class V>
    void Describe(V& v) {
      v(o->start_threshold, {.name = "start_threshold", .range = fields::In(-1, 1), .unit = "cosine",
                             .doc = "discrete: similarity to vote for the plan's start frame (none = discrete's)"});
      v(o->max_unlocalized_steps, {.name = "max_unlocalized_steps", .range = fields::In(1, 1e6), .unit = "frames",
                                   .doc = "discrete: frames without a plan before FAILED"});
      v(o->done_at_closest_goal_view, {.name = "done_at_closest_goal_view",
                                       .doc = "discrete: judge DONE against the goal's closest view"});
      v(o->replan_lost_steps, {.name = "replan_lost_steps", .range = fields::In(0, 1e6), .unit = "frames",
                               .doc = "discrete: plan again after this many lost frames (0 = never)"});
    }
  };

  NavigatorOptions();
  bool IsValid(std::string* error) const;
};

// One option of NavigatorOptions by name, for settings that arrive as
// text or numbers (--controller, the ROS node's parameters, Python's
// `controller` dict): "continuous.<field>" and "discrete.<field>" (the
// controllers' options), "navigator.<field>" (this struct's), derived from
// the structs' Describe (fields::SetByName). Integers must be whole, flags
// 0 or 1 (text: also true/false), an optional may be "none" (text); the
// ranges stay in the structs' IsValid. Throws robohop::Error naming the
// option (unknown, with the valid names; not finite, not whole, not a
// flag), changing nothing.
void SetNavigatorOption(NavigatorOptions& options, const std::string& name, double value);
void SetNavigatorOption(NavigatorOptions& options, const std::string& name, const std::string& text);
// Every name SetNavigatorOption accepts, sorted.
std::vector<std::string> NavigatorOptionNames();

// One step of the loop: the command and what it rests on.
struct NavigationStep {
  Command command;                    // v (m/s), omega (rad/s), state, matches, localized frame
  StopReason reason = StopReason::kNone;
  std::size_t step = 0;               // frames since the goal was set (this one included)
  // Hops left: continuous, the smallest over the matches; discrete, along
  // the plan from its current node; -1 unknown.
  int path_length = -1;
  // Discrete: the map frame of command.target (the plan node tracked), set
  // by the Navigator from its map; the frame a discrete step localizes in
  // (report::ReportNavigationStep). None without a target.
  std::optional<FrameId> target_frame;

  // True when the command is zero from now on (done, failed, stopped, idle).
  bool Final() const;
};

// The node of segment `segment` of `frame`; throws robohop::Error naming
// the frame and segment when either is out of range.
NodeId NodeOfFrameSegment(const TopologicalMap& map, std::uint32_t frame, std::uint32_t segment);
// The map node whose CLIP vector best matches `text` (nodes flagged in
// `exclude`, e.g. stuff, left out); throws robohop::Error when the map has
// no CLIP vectors or no eligible node.
NodeId NodeOfText(const TopologicalMap& map, TextEncoder& encoder, const std::string& text,
                  const std::vector<bool>* exclude = nullptr);

// What SetGoal does with a goal that no map node outside the goal set
// reaches in the planning graph: refuse it (front ends: an operator's
// mistake, said at once with the reason), or accept it and fail every step
// with kUnreachable (evaluations, which count such a trial as failed).
enum class UnreachableGoal { kRefuse, kAccept };

class Navigator {
 public:
  // Throws robohop::Error on invalid options or a null map.
  Navigator(std::shared_ptr<const NavigationMap> map, const NavigatorOptions& options = {});
  ~Navigator();
  Navigator(const Navigator&) = delete;
  Navigator& operator=(const Navigator&) = delete;

  // Sets the goal and starts a new episode: one search from the goal nodes
  // (path lengths), a fresh controller. Throws robohop::Error, keeping the
  // current goal, when `goals` is empty or holds an id out of range, and
  // (kRefuse) when no node outside the goal set reaches it: the message
  // names each goal node (frame, segment) and why it is cut off, e.g. "it
  // covers 11.7% of its frame, more than stuff_area_fraction 0.1", with the
  // option that changes it.
  void SetGoal(const std::vector<NodeId>& goals, UnreachableGoal unreachable = UnreachableGoal::kRefuse);
  // Ends the episode: zero commands (kStopped) until the next SetGoal.
  void Stop();

  // One frame: a BGR 8-bit image of any size with the map's aspect ratio
  // (within kMaxAspectMismatch), resized to the map's processing size, then
  // segmented and described as the map's frames were. Throws robohop::Error
  // naming both sizes for another aspect ratio: stretched, every segment's
  // offset and area would be off (crop the image to the map's aspect, or map
  // with this camera). A map built from your own descriptors ('npy') cannot
  // describe an image: the dimension check below refuses it, saying so.
  NavigationStep Step(const cv::Mat& image_bgr);
  static constexpr double kMaxAspectMismatch = 0.01;  // relative
  // One frame already segmented and described (e.g. your own models, or
  // ground-truth segments). Throws robohop::Error, before any arithmetic,
  // when its descriptor rows are not one per segment, when their dimension
  // differs from the map's node descriptors' (both named, and what to do:
  // DescriptorDimensionMessage), or when image_size (the segments'
  // coordinates) has another aspect ratio than the map's frames.
  NavigationStep Step(const Observation& observation);

  const NavigationMap& map() const { return *map_; }
  const NavigatorOptions& options() const { return options_; }
  const std::vector<NodeId>& goals() const { return goals_; }
  // Path lengths to the goal; null before SetGoal.
  const GoalDistances* goal_distances() const { return distances_.get(); }
  // Discrete mode: the plan followed (empty before the robot localized);
  // valid until the next Step() or SetGoal() (a replan replaces it).
  const std::vector<NodeId>& plan() const;
  // Discrete mode: plans made again after being lost (replan_lost_steps).
  int replans() const { return replans_; }
  // The last frame Step(image) processed (processing size) and its
  // observation; empty before the first such step.
  const cv::Mat& last_image() const { return last_image_; }
  const Observation& last_observation() const { return last_observation_; }

 private:
  NavigationStep Final(ControlState state, StopReason reason) const;
  // The checks Step(observation) makes before any product (see there).
  void RequireMatchable(const Observation& observation) const;
  // Why no node outside `goals` reaches them (SetGoal's refusal).
  std::string UnreachableMessage(const std::vector<NodeId>& goals) const;
  // Discrete: localize `observation`, plan to the goals and start a fresh
  // controller on that plan; false (nothing changed) when it localizes
  // nowhere or no path leads from there. The controller starts with
  // `lost_steps` lost frames (DiscreteController's).
  bool StartPlan(const Observation& observation, int lost_steps = 0);

  std::shared_ptr<const NavigationMap> map_;
  NavigatorOptions options_;
  std::unique_ptr<FrameProcessor> processor_;  // made on the first image
  std::vector<NodeId> goals_;
  std::unique_ptr<GoalDistances> distances_;
  std::optional<ContinuousController> continuous_;
  std::optional<DiscreteController> discrete_;
  bool has_goal_ = false, stopped_ = false, unreachable_ = false;
  int unlocalized_steps_ = 0;
  int replans_ = 0;
  std::size_t step_ = 0;
  cv::Mat last_image_;
  Observation last_observation_;
};

}  // namespace robohop::navigation
