// The robohop command-line tool: one binary, a table of subcommands. Each
// subcommand parses its flags into a typed options struct and calls a typed
// function returning a JSON result, printed as text or (--json) as JSON.
// Tests call the typed functions directly.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robohop/evaluation/localization_eval.h"
#include "robohop/localization/localizer.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/planning/planner.h"

namespace robohop::cli {

using Json = nlohmann::json;

struct MapCommand {
  std::vector<std::string> inputs;  // image files and/or folders
  std::string output;               // map file
  bool append = false;              // add frames to an existing map
  bool overwrite = false;           // replace an existing map
  MapBuildOptions build;
  int threads = 0;                  // 0: all hardware threads
  bool progress = true;
};
Json RunMap(const MapCommand& command);

struct InfoCommand {
  std::string map;
};
Json RunInfo(const InfoCommand& command);

// Endpoints of a plan: node ids or frames (any node of the frame).
struct PlanEndpoints {
  std::optional<std::uint32_t> from_node, to_node, from_frame, to_frame;
};

struct PlanCommand {
  std::string map;
  PlanEndpoints endpoints;
  PlanMode mode = PlanMode::kIntraDt;
  std::string draw_path;  // optional PNG of the plan
};
// Returns {"status": "found"|"unreachable", "cost", "nodes", "edges", ...}.
Json RunPlan(const PlanCommand& command);

struct LocalizeCommand {
  std::string map;
  std::vector<std::string> images;
  LocalizerOptions localizer;
  bool resize = false;  // resize images of another size to the map's
  int threads = 0;
  bool progress = true;
};
Json RunLocalize(const LocalizeCommand& command);

struct DrawCommand {
  enum class Kind { kFrame, kMatches, kPlan } kind = Kind::kFrame;
  std::string map;
  std::string output;
  std::uint32_t frame_a = 0, frame_b = 1;
  PlanEndpoints endpoints;
  PlanMode mode = PlanMode::kIntraDt;
};
Json RunDraw(const DrawCommand& command);

struct EvalLocalizationCommand {
  std::vector<std::string> map_images;
  std::vector<std::string> query_images;
  LocalizationEvalOptions eval;
  int threads = 0;
  bool progress = true;
};
Json RunEvalLocalization(const EvalLocalizationCommand& command);

struct DemoCommand {
  std::string output_dir = "robohop_demo";
  int frames = 24;
  std::uint32_t seed = 1;
};
Json RunDemo(const DemoCommand& command);

// Text renderings of the results above.
std::string FormatMap(const Json& result);
std::string FormatInfo(const Json& result);
std::string FormatPlan(const Json& result);
std::string FormatLocalize(const Json& result);
std::string FormatDraw(const Json& result);
std::string FormatEvalLocalization(const Json& result);
std::string FormatDemo(const Json& result);

// Shared helpers.
Json PlanToJson(const TopologicalMap& map, const PlanResult& plan, PlanMode mode);
PlanResult PlanBetween(const TopologicalMap& map, const Planner& planner, const PlanEndpoints& ends);

}  // namespace robohop::cli
