// Navigation subcommands (issue 5): sim, navigate, eval navigation|yaw.
#include "robohop/cli/subcommand.h"

namespace robohop::cli {

std::vector<Subcommand> NavigationSubcommands() { return {}; }

std::vector<NestedAction> AddNavigationEvals(CLI::App& eval, bool& json) { return {}; }

}  // namespace robohop::cli
