// Flags shared by several subcommands.
#pragma once

#include <CLI/CLI.hpp>

#include "robohop/cli/commands.h"

namespace robohop::cli {

// Segmenter, describer, graph and size flags of MapBuildOptions.
void AddBuildFlags(CLI::App& app, MapBuildOptions& build);
void AddThreadsFlag(CLI::App& app, int& threads);
void AddEndpointFlags(CLI::App& app, PlanEndpoints& ends);
void AddModeFlag(CLI::App& app, PlanMode& mode);

}  // namespace robohop::cli
