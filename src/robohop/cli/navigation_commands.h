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
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/evaluation/yaw_eval.h"

namespace robohop::cli {

struct EvalNavigationCommand {
  NavigationEvalOptions eval;
  bool list_episodes = true;  // include the per-episode array in the JSON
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
// (core/fields.h Infos): {"options": [{"name", "group", "set_by", "type",
// "default", "range", "unit", "doc"}, ...]} (run_eval_navigation.cc).
Json RunOptions();
std::string FormatOptions(const Json& result);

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
  std::string goal_text, clip_model, device = "cpu";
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
};
Json RunNavigate(const NavigateCommand& command);
std::string FormatNavigate(const Json& result);

// Table entries (navigation_table.cc): `navigate`, and the `navigation`
// and `yaw` kinds of `eval`.
Subcommand NavigateSubcommand();
std::vector<NestedAction> AddEvalNavigationKinds(CLI::App& eval, bool& json);

}  // namespace robohop::cli
