// robohop: segment-based topological maps (RoboHop) from the command line.
// One binary, a table of subcommands; each parses its flags into a typed
// command struct (commands.h) and prints the result as text or --json.
// Exit codes: 0 success, 1 bad input or failure (message names the file or
// option), 2 usage error, 3 no path (plan).
#include <cctype>
#include <cstdio>
#include <functional>
#include <iostream>

#include <CLI/CLI.hpp>

#include "robohop/cli/commands.h"
#include "robohop/cli/flags.h"
#include "robohop/cli/subcommand.h"
#include "robohop/core/error.h"

namespace robohop::cli {

namespace {

// The first command-line token that names no subcommand or option where it
// stands ("frobnicate", "map --bogus"), as a message; "" when all are known.
// CLI11 reports a missing positional or subcommand first, which hides it.
std::string UnknownToken(CLI::App& app, int argc, char** argv) {
  CLI::App* at = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string token = argv[i];
    if (token == "--") break;
    const bool number = token.size() > 1 && (std::isdigit(static_cast<unsigned char>(token[1])) || token[1] == '.');
    if (token.size() > 1 && token[0] == '-' && !number) {
      const std::string name = token.substr(0, token.find('='));
      bool known = false;
      for (CLI::App* a = at; a != nullptr && !known; a = a->get_parent())
        known = a->get_option_no_throw(name) != nullptr;
      if (!known && name != "-h" && name != "--help") return "unknown option '" + name + "'";
      continue;
    }
    CLI::App* sub = nullptr;
    for (CLI::App* s : at->get_subcommands({}))
      if (s->check_name(token)) sub = s;
    if (sub != nullptr) {
      at = sub;
    } else if (at == &app) {
      return "unknown command '" + token + "'";
    }
  }
  return "";
}

}  // namespace

int Main(int argc, char** argv) {
  CLI::App app{"robohop: segment-based topological maps for visual navigation (RoboHop)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "robohop 0.1.0");
  bool json = false;
  std::function<int()> action;
  std::vector<Subcommand> table = CoreSubcommands();
  for (auto* more : {&NavigationSubcommands, &ModelSubcommands, &ViewerSubcommands, &SessionSubcommands}) {
    for (Subcommand& s : more()) table.push_back(std::move(s));
  }
  for (const Subcommand& s : table) {
    CLI::App* sub = app.add_subcommand(s.name, s.description);
    sub->add_flag("--json", json, "Print the result as JSON");
    auto run = s.setup(*sub, json);
    // `draw plan ... --json`, `eval association ... --json`: nested
    // subcommands take the flag too.
    for (CLI::App* nested : sub->get_subcommands({})) nested->add_flag("--json", json, "Print the result as JSON");
    sub->final_callback([&action, run] { action = run; });
  }
  MakeNumbersStrict(app);
  const auto usage = [](const std::string& message) {
    std::fprintf(stderr, "robohop: usage: %s\nRun with --help for more information.\n", message.c_str());
    return 2;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (const std::string bad = UnknownToken(app, argc, argv); !bad.empty() && e.get_exit_code() != 0) {
      return usage(bad);
    }
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return action ? action() : 2;
  } catch (const Error& e) {
    // An option's rule lives in its struct's IsValid, which names the field;
    // a message naming a field the user sets by a flag is a usage error.
    bool named = false;
    const std::string message = NameFlags(app, e.what(), &named);
    if (named || dynamic_cast<const UsageError*>(&e) != nullptr) return usage(message);
    std::fprintf(stderr, "robohop: error: %s\n", message.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robohop: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace robohop::cli

int main(int argc, char** argv) { return robohop::cli::Main(argc, argv); }
