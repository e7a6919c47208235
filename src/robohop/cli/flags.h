// Flags shared by several subcommands.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "robohop/cli/commands.h"
#include "robohop/cli/declared_flags.h"

namespace robohop::navigation {
struct NavigationMapOptions;
struct NavigatorOptions;
}

namespace robohop::cli {

// --device NAME: the device models run on (the names of Device,
// core/device.h: cpu or cuda; another is a usage error listing them); `set`
// receives it (map: all three models').
CLI::Option* AddDeviceFlag(CLI::App& app, std::function<void(Device)> set, const std::string& description,
                           Device default_device = Device::kCpu);
CLI::Option* AddDeviceFlag(CLI::App& app, Device& device, const std::string& description);

// Returns the options it added (map --append checks which were given).
std::vector<CLI::Option*> AddBuildFlags(CLI::App& app, MapBuildOptions& build);
// The keypoint flags of MapBuildOptions (--keypoints, --max-keypoints, ...,
// --association); part of AddBuildFlags, and alone where a command sets its
// own image size (eval yaw).
void AddKeypointFlags(CLI::App& app, MapBuildOptions& build);
// The options among `options` the user gave, as typed: "--width 64".
std::vector<std::string> GivenOptions(const std::vector<CLI::Option*>& options);
void AddThreadsFlag(CLI::App& app, int& threads);
// The navigation map's flags, derived from NavigationMapOptions (--layers,
// --stuff-area-fraction, --stuff-width-fraction, --retriangulate; navigate,
// eval navigation, eval yaw).
void AddNavigationMapFlags(CLI::App& app, navigation::NavigationMapOptions& options);
// The controller's flags, derived from NavigatorOptions (--continuous-tau,
// --discrete-lookahead, --navigator-replan-lost-steps, ...; `aliases`: the
// names the command knew some by), then --controller (AddControllerFlag).
void AddNavigatorFlags(CLI::App& app, navigation::NavigatorOptions& options, const std::vector<FlagAlias>& aliases = {});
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
