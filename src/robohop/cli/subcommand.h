// The subcommand table behind `robohop`: each entry adds its flags to a
// CLI11 app and returns the action to run after parsing. The table is split
// by area so each area's commands live beside their code:
//   core_table.cc        demo, map, info, plan, localize, draw, export,
//                        bench, pano, eval localization|association
//   navigation_table.cc  sim, navigate, eval navigation|yaw
//   model_table.cc       query, tokenize (neural models, open vocabulary)
//   run_serve.cc         serve (the map viewer in the browser)
//   run_merge.cc         merge (multi-session maps, session_commands.h)
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "robohop/cli/commands.h"

namespace robohop::cli {

struct Subcommand {
  const char* name;
  const char* description;
  // Adds the subcommand's flags; returns the action run after parsing.
  std::function<std::function<int()>(CLI::App&, bool& json)> setup;
};

// Prints `result` as JSON (json = true) or through `format`; returns 0.
int Emit(const Json& result, bool json, std::string (*format)(const Json&));
// A typed result R (a command's report): --json prints ResultJson(result),
// declared beside R; the text comes from `format(result)`. Returns 0.
int EmitText(const std::string& text);
template <class R>
int Emit(const R& result, bool json, std::string (*format)(const R&)) {
  return json ? Emit(ResultJson(result), true, nullptr) : EmitText(format(result));
}

std::vector<Subcommand> CoreSubcommands();
std::vector<Subcommand> NavigationSubcommands();
std::vector<Subcommand> ModelSubcommands();
std::vector<Subcommand> ViewerSubcommands();
std::vector<Subcommand> SessionSubcommands();

// Nested `eval` kinds contributed by other areas: each adds its subcommand
// to `eval` and pairs it with the action to run when it was the one parsed.
using NestedAction = std::pair<CLI::App*, std::function<int()>>;
std::vector<NestedAction> AddNavigationEvals(CLI::App& eval, bool& json);

}  // namespace robohop::cli
