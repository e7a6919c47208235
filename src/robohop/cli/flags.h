// Flags shared by several subcommands.
#pragma once

#include <CLI/CLI.hpp>

#include "robohop/cli/commands.h"

namespace robohop::navigation {
struct NavigationMapOptions;
struct NavigatorOptions;
}

namespace robohop::cli {

// Segmenter, describer, graph and size flags of MapBuildOptions.
// The library names an option in its IsValid messages by the field it
// checks ("SegmenterOptions.masks_dir", "LlmOptions.url"); the CLI records
// which flag sets which field, so that the message the user reads names the
// flag they typed ("--masks"). Returns `option`.
CLI::Option* SetsField(CLI::Option* option, const std::string& field);
// `message` with each field bound (by SetsField) to an option of `app` or of
// its parsed subcommands replaced by the flag's name; *named (when non-null)
// tells whether any was.
std::string NameFlags(const CLI::App& app, const std::string& message, bool* named = nullptr);

// Returns the options it added (map --append checks which were given).
std::vector<CLI::Option*> AddBuildFlags(CLI::App& app, MapBuildOptions& build);
// The keypoint flags of MapBuildOptions (--keypoints, --max-keypoints, ...,
// --association); part of AddBuildFlags, and alone where a command sets its
// own image size (eval yaw).
void AddKeypointFlags(CLI::App& app, MapBuildOptions& build);
// The options among `options` the user gave, as typed: "--width 64".
std::vector<std::string> GivenOptions(const std::vector<CLI::Option*>& options);
void AddThreadsFlag(CLI::App& app, int& threads);
// The planning graph's flags of NavigationMapOptions: --retriangulate, and the stuff
// rule --stuff-area-fraction / --stuff-width-fraction (navigate, eval navigation, eval yaw).
void AddPlanningGraphFlags(CLI::App& app, navigation::NavigationMapOptions& options);
// --controller NAME=VALUE (repeatable, or a comma list): any controller
// option by name (navigation::SetNavigatorOption: "continuous.tau=6",
// "discrete.done_frames=2", "continuous.goal_lock=false"), applied after
// the command's own flags. An unknown name, a bad value or one out of the
// option's range (its IsValid) is a usage error naming --controller.
void AddControllerFlag(CLI::App& app, navigation::NavigatorOptions& options);
void AddEndpointFlags(CLI::App& app, PlanEndpoints& ends);
void AddModeFlag(CLI::App& app, PlanMode& mode);

// Numbers as a user means them, on every numeric option of `app` and its
// subcommands (by CLI11's type name): integers decimal only (CLI11 would
// read "010" as octal 8 and accept hex and binary), floats finite, and no
// empty values. A violation is a usage error naming the flag and the value.
void MakeNumbersStrict(CLI::App& app);

}  // namespace robohop::cli
