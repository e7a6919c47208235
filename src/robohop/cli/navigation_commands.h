// Navigation commands: `robohop navigate` (the closed loop of
// localize, plan, control on the simulator or an image source),
// `robohop eval navigation` (the closed-loop suite) and `robohop eval yaw`
// (pure rotation on a panorama). Typed commands returning JSON, as in
// commands.h.
#pragma once

#include <optional>
#include <string>

#include "robohop/cli/commands.h"
#include "robohop/cli/subcommand.h"
#include "robohop/core/fields.h"
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/evaluation/yaw_eval.h"
#include "robohop/report/report.h"

namespace robohop::cli {

struct EvalNavigationCommand {
  NavigationEvalOptions eval;
  bool list_episodes = true;  // include the per-episode array in the JSON
  // --combine: the shard files (or folders of them) of one sharded run
  // (NavigationEvalOptions::shard), joined into the whole run's result
  // (CombineNavigationShards) instead of running; eval.output_dir, when
  // given, gets the whole run's episodes.csv.
  std::vector<std::string> combine;
};
// What `robohop eval navigation` found, typed: the suite's result and the
// options it ran under.
struct EvalNavigationReport {
  NavigationEvalOptions options;
  NavigationEvalResult result;
  bool list_episodes = true;  // the per-episode array in the JSON
};
EvalNavigationReport RunEvalNavigation(const EvalNavigationCommand& command);
// {"success_rate", "spl", "soft_spl", "seconds", "seconds_per_step",
//  "summaries": [...], "episodes": [...] ([] without list_episodes),
//  "options": {...}}; settings, modes and splits by their declared names.
Json ResultJson(const EvalNavigationReport& report);
std::string FormatEvalNavigation(const EvalNavigationReport& report);

struct EvalYawCommand {
  std::string panorama;
  YawEvalOptions eval;
};
// What `robohop eval yaw` found, typed: the result on the panorama and the
// options it ran under.
struct EvalYawReport {
  std::string panorama;
  YawEvalOptions options;
  YawEvalResult result;
};
EvalYawReport RunEvalYaw(const EvalYawCommand& command);
// {"panorama", "success_rate", "success_rate_per_mode": {mode: rate},
//  "map": {...}, "trials": [...], "seconds", "options": {...}}.
Json ResultJson(const EvalYawReport& report);
std::string FormatEvalYaw(const EvalYawReport& report);

// robohop options: every declared navigation map and controller option
// (core/fields.h Infos), by group (run_eval_navigation.cc).
struct OptionGroup {
  std::string group;   // "navigation map", "controller"
  std::string set_by;  // how the front ends set them
  std::vector<fields::Info> options;
};
struct OptionsReport {
  std::vector<OptionGroup> groups;
};
OptionsReport RunOptions();
// {"options": [{"name", "group", "set_by", "type", "default", "range",
// "unit", "doc"}, ...]}, the groups one after the other.
Json ResultJson(const OptionsReport& report);
std::string FormatOptions(const OptionsReport& report);

// robohop navigate MAP: per frame, observe (simulator render or the next
// image), localize/plan/control, print (frame, state, v, omega); in the
// simulator also step the robot.
struct NavigateCommand {
  std::string map;
  // The goal (exactly one): nodes (one, or a goal set, planned to as one
  // goal as eval navigation's), a frame + segment index, or a text
  // matched against the map's CLIP vectors (with clip_model).
  std::vector<std::uint32_t> goal_nodes;
  std::optional<std::uint32_t> goal_frame, goal_segment;
  std::string goal_text, clip_model;
  Device device = Device::kCpu;
  // Sources (exactly one): simulator (seed; the robot simulation::SimRobot, with
  // the bumper reflex, as eval navigation drives), image folder, video, camera.
  bool sim = false;
  std::uint32_t seed = 1;
  std::optional<simulation::Pose2D> start;  // simulator start (default: the teach start; must be free space)
  std::string images, video;
  std::optional<int> camera;
  int max_steps = 500;
  std::string record_dir;  // first-person frames + top-down trajectory
  bool overwrite = false;  // replace an earlier run recorded in record_dir
  navigation::NavigationMapOptions navigation_map;  // layers, stuff fractions
  navigation::NavigatorOptions navigator;           // mode and controllers (the tuned defaults)
  // Called with each frame's JSON line (the CLI prints it); may be empty.
  std::function<void(const Json&)> on_frame;
  // The run's own option, declared (core/fields.h): --max-steps.
  template <class V>
  void Describe(V& v) {
    v(max_steps, {.name = "max_steps", .range = fields::In(1, 10000000), .unit = "frames", .doc = "most frames"});
  }
};
// One frame of a navigate run: the Navigator's step as the report module
// writes it, and in the simulator the robot's pose after it.
struct NavigateFrame {
  int frame = 0;
  report::NavigationStepReport step;
  std::optional<simulation::Pose2D> pose;  // simulator only
  bool collided = false;                   // simulator: this step's motion was blocked
};
// The step's JSON (report::NavigationStepJson) with "frame" and, in the
// simulator, "pose" {x, y, yaw} and "collided": one line of --json.
Json FrameJson(const NavigateFrame& frame);

// What `robohop navigate` did, typed.
struct NavigateReport {
  std::string map;
  std::vector<std::uint32_t> goals;  // the goal set (one node, or several)
  navigation::ControllerMode mode = navigation::ControllerMode::kContinuous;
  std::vector<NavigateFrame> frames;
  std::string final_state = "none";  // the last command's state ("none" without frames)
  // Why it ended: the Navigator's stop reason, "step limit", "the source
  // ended" or "no frames from the source".
  std::string reason;
  int max_steps = 0;
  bool sim = false;
  // Simulator only: the final pose and collisions, the goal's place in the
  // world (goal_in_world says what it is, or why it is unknown) and the
  // final geodesic distance to it (none: unknown or unreachable).
  simulation::Pose2D final_pose;
  int collisions = 0;
  std::string goal_in_world;
  std::optional<double> final_distance_m;
  std::string topdown;  // the top-down figure written with --record ("" none)
};
NavigateReport RunNavigate(const NavigateCommand& command);
// {"map", "goal_node", "goal_nodes"? (a set), "mode", "frames" (count),
//  "final_state", "reason", "max_steps", "commands": [FrameJson...], and in
//  the simulator "final_pose", "collisions", "goal_in_world",
//  "final_distance_m" (null unknown), "topdown"?}; --record's run.json.
Json ResultJson(const NavigateReport& report);
std::string FormatNavigate(const NavigateReport& report);

// Table entries (navigation_table.cc): `navigate`, and the `navigation`
// and `yaw` kinds of `eval`.
Subcommand NavigateSubcommand();
std::vector<NestedAction> AddEvalNavigationKinds(CLI::App& eval, bool& json);

}  // namespace robohop::cli
