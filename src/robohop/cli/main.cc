// robohop: segment-based topological maps (RoboHop) from the command line.
// One binary, a table of subcommands; each parses its flags into a typed
// command struct (commands.h) and prints the result as text or --json.
// Exit codes: 0 success, 1 bad input or failure (message names the file or
// option), 2 usage error, 3 no path (plan).
#include <cstdio>
#include <functional>
#include <iostream>

#include <CLI/CLI.hpp>

#include "robohop/cli/commands.h"
#include "robohop/cli/flags.h"
#include "robohop/core/error.h"

namespace robohop::cli {
namespace {

struct Subcommand {
  const char* name;
  const char* description;
  // Adds the subcommand's flags; returns the action run after parsing.
  std::function<std::function<int()>(CLI::App&, bool& json)> setup;
};

int Emit(const Json& result, bool json, std::string (*format)(const Json&)) {
  if (json) std::cout << result.dump(2) << "\n";
  else std::cout << format(result);
  return 0;
}

const std::vector<Subcommand>& Table() {
  static const std::vector<Subcommand> table = {
      {"demo", "Render a synthetic sequence, map it, plan across it and draw the plan (no downloads)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<DemoCommand>();
         app.add_option("-o,--output", c->output_dir, "Output folder")->capture_default_str();
         app.add_option("--frames", c->frames, "Number of frames")->check(CLI::Range(2, 10000))->capture_default_str();
         app.add_option("--seed", c->seed, "Scene seed")->capture_default_str();
         return [c, &json] { return Emit(RunDemo(*c), json, FormatDemo); };
       }},
      {"map", "Build a map file from images (folders or files, in order)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<MapCommand>();
         app.add_option("inputs", c->inputs, "Image files or folders")->required();
         app.add_option("-o,--output", c->output, "Map file to write")->required();
         app.add_flag("--append", c->append, "Add the images as new frames of an existing map");
         app.add_flag("--overwrite", c->overwrite, "Replace an existing map file");
         AddBuildFlags(app, c->build);
         AddThreadsFlag(app, c->threads);
         return [c, &json] {
           c->progress = !json;
           return Emit(RunMap(*c), json, FormatMap);
         };
       }},
      {"info", "Print a map's counts, options and degree statistics",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<InfoCommand>();
         app.add_option("map", c->map, "Map file")->required();
         return [c, &json] { return Emit(RunInfo(*c), json, FormatInfo); };
       }},
      {"plan", "Plan a segment-level path (inter-image edges cost 0, intra-image hops 1)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<PlanCommand>();
         app.add_option("map", c->map, "Map file")->required();
         AddEndpointFlags(app, c->endpoints);
         AddModeFlag(app, c->mode);
         app.add_option("--draw", c->draw_path, "Also draw the plan to this PNG");
         return [c, &json] {
           const Json r = RunPlan(*c);
           Emit(r, json, FormatPlan);
           return r["status"] == "found" ? 0 : 3;
         };
       }},
      {"localize", "Localize images in a map by segment retrieval and frame voting",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<LocalizeCommand>();
         app.add_option("map", c->map, "Map file")->required();
         app.add_option("images", c->images, "Query image files or folders")->required();
         app.add_option("--layers", c->localizer.layers, "Aggregation layers (Eq. 2)")
             ->check(CLI::Range(0, 8))->capture_default_str();
         app.add_option("--threshold", c->localizer.match_threshold, "Match similarity threshold")
             ->check(CLI::Range(-1.0, 1.0))->capture_default_str();
         app.add_flag("--sequence", c->localizer.query_sequence,
                      "Treat the query images as a sequence (aggregate over inter-image edges too)");
         app.add_flag("--resize", c->resize, "Resize images of another size to the map's frame size");
         AddThreadsFlag(app, c->threads);
         return [c, &json] {
           c->progress = !json;
           return Emit(RunLocalize(*c), json, FormatLocalize);
         };
       }},
      {"draw", "Draw a frame's segments and edges, inter-image matches, or a plan to PNG",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<DrawCommand>();
         app.require_subcommand(1);
         auto* frame = app.add_subcommand("frame", "A frame with its segments, centroids and intra edges");
         frame->add_option("map", c->map, "Map file")->required();
         frame->add_option("frame", c->frame_a, "Frame index")->required();
         frame->add_option("-o,--output", c->output, "PNG to write")->required();
         frame->callback([c] { c->kind = DrawCommand::Kind::kFrame; });
         auto* matches = app.add_subcommand("matches", "Inter-image matches between two frames");
         matches->add_option("map", c->map, "Map file")->required();
         matches->add_option("frame_a", c->frame_a, "First frame")->required();
         matches->add_option("frame_b", c->frame_b, "Second frame")->required();
         matches->add_option("-o,--output", c->output, "PNG to write")->required();
         matches->callback([c] { c->kind = DrawCommand::Kind::kMatches; });
         auto* plan = app.add_subcommand("plan", "A plan: the frames it crosses, its segments and hops");
         plan->add_option("map", c->map, "Map file")->required();
         AddEndpointFlags(*plan, c->endpoints);
         AddModeFlag(*plan, c->mode);
         plan->add_option("-o,--output", c->output, "PNG to write")->required();
         plan->callback([c] { c->kind = DrawCommand::Kind::kPlan; });
         return [c, &json] { return Emit(RunDraw(*c), json, FormatDraw); };
       }},
      {"eval", "Evaluate: `eval localization` (segment-level Recall@1 per layer)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<EvalLocalizationCommand>();
         app.require_subcommand(1);
         auto* loc = app.add_subcommand("localization", "Segment- and image-level Recall@1 of a query sequence");
         loc->add_option("--map-images", c->map_images, "Map image folder or files")->required();
         loc->add_option("--query-images", c->query_images, "Query image folder or files")->required();
         loc->add_option("--radius", c->eval.radius, "Localization radius in frames")
             ->check(CLI::Range(0, 100000))->capture_default_str();
         loc->add_option("--layers", c->eval.layers, "Layer counts to evaluate")
             ->delimiter(',')->check(CLI::Range(0, 8))->capture_default_str();
         auto inter = std::make_shared<std::string>("both");
         loc->add_option("--inter", *inter, "Inter-image edges: on, off or both")
             ->check(CLI::IsMember({"on", "off", "both"}))->capture_default_str();
         AddBuildFlags(*loc, c->eval.build);
         AddThreadsFlag(*loc, c->threads);
         return [c, inter, &json] {
           c->eval.inter = *inter == "on" ? std::vector<bool>{true}
                         : *inter == "off" ? std::vector<bool>{false} : std::vector<bool>{false, true};
           c->progress = !json;
           return Emit(RunEvalLocalization(*c), json, FormatEvalLocalization);
         };
       }},
  };
  return table;
}

}  // namespace

int Main(int argc, char** argv) {
  CLI::App app{"robohop: segment-based topological maps for visual navigation (RoboHop)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "robohop 0.1.0");
  bool json = false;
  std::function<int()> action;
  for (const Subcommand& s : Table()) {
    CLI::App* sub = app.add_subcommand(s.name, s.description);
    sub->add_flag("--json", json, "Print the result as JSON");
    auto run = s.setup(*sub, json);
    sub->final_callback([&action, run] { action = run; });
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return action ? action() : 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "robohop: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robohop: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace robohop::cli

int main(int argc, char** argv) { return robohop::cli::Main(argc, argv); }
