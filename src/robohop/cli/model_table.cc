// Model subcommands (issue 4): query, tokenize.
#include "robohop/cli/subcommand.h"

namespace robohop::cli {

std::vector<Subcommand> ModelSubcommands() { return {}; }

}  // namespace robohop::cli
