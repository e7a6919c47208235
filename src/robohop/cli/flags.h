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

// Numbers as a user means them, on every numeric option of `app` and its
// subcommands (by CLI11's type name): integers decimal only (CLI11 would
// read "010" as octal 8 and accept hex and binary), floats finite, and no
// empty values. A violation is a usage error naming the flag and the value.
void MakeNumbersStrict(CLI::App& app);

}  // namespace robohop::cli
