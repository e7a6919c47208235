// The output folder of a command that writes one run into it (`sim teach
// -o`, `navigate --record`): one rule for refusing to overwrite.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "robohop/core/error.h"

namespace robohop::cli {

// Creates `dir` when absent. Refuses (robohop::Error naming `flag`) a path
// that is not a folder, and a non-empty folder unless `overwrite`; with
// overwrite, removes only the entries `is_run_entry` accepts (what an
// earlier run wrote: `run` names it in the message) and keeps the rest.
inline void PrepareRunFolder(const std::string& dir, const std::string& flag, bool overwrite, const std::string& run,
                             const std::function<bool(const std::filesystem::path&)>& is_run_entry) {
  namespace fs = std::filesystem;
  const fs::path root(dir);
  std::error_code ec;
  if (fs::exists(root, ec)) {
    Require(fs::is_directory(root, ec), flag + ": " + dir + " exists and is not a folder");
    if (!fs::is_empty(root, ec)) {
      Require(overwrite, flag + ": " + dir + " is not empty (pass --overwrite to replace its " + run + ")");
      for (const auto& e : fs::directory_iterator(root, ec)) {
        if (!is_run_entry(e.path())) continue;
        fs::remove_all(e.path(), ec);
        Require(!ec, "cannot remove " + e.path().string() + ": " + ec.message());
      }
    }
  }
  fs::create_directories(root, ec);
  Require(!ec, flag + ": cannot create " + dir + (ec ? " (" + ec.message() + ")" : ""));
}

}  // namespace robohop::cli
