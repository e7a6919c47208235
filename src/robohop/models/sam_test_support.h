// Test-only: writes the SAM / FastSAM stand-in model folders once per test
// process family by running tools/export/make_sam_test_models.py with
// /usr/bin/python3 (into the temp directory, keyed by the scripts' mtimes),
// or says why not (no libtorch build, no python, no torch in python).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "robohop/models/runtime.h"

namespace robohop::models::testing {

inline std::string SamTestModels(std::string* why) {
#ifndef ROBOHOP_SOURCE_DIR
  *why = "ROBOHOP_SOURCE_DIR is not defined for this test";
  return "";
#else
  namespace fs = std::filesystem;
  if (!TorchEnabled()) {
    *why = TorchDisabledMessage();
    return "";
  }
  const fs::path python = "/usr/bin/python3";
  const fs::path tools = fs::path(ROBOHOP_SOURCE_DIR) / "tools" / "export";
  if (!fs::exists(python)) {
    *why = "/usr/bin/python3 not found (needed with torch to write the SAM test models)";
    return "";
  }
  std::uint64_t key = 0;
  for (const char* f : {"make_sam_test_models.py", "sam_stand_ins.py", "export_sam.py",
                        "export_fastsam.py"}) {
    std::error_code ec;
    const auto t = fs::last_write_time(tools / f, ec);
    key = key * 1000003u + static_cast<std::uint64_t>(t.time_since_epoch().count());
  }
  const fs::path dir = fs::temp_directory_path() / ("robohop_sam_test_models_" + std::to_string(key));
  const auto read = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  if (!fs::exists(dir / "done")) {
    const fs::path tmp = dir.string() + ".tmp" + std::to_string(::getpid());
    fs::create_directories(tmp);
    const std::string cmd = python.string() + " " + (tools / "make_sam_test_models.py").string() +
                            " " + tmp.string() + " > " + (tmp / "log.txt").string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
      *why = "make_sam_test_models.py failed: " + read(tmp / "log.txt");
      return "";
    }
    std::ofstream(tmp / "done") << "ok\n";
    std::error_code ec;
    fs::rename(tmp, dir, ec);  // another process may have won the race
    if (ec) fs::remove_all(tmp, ec);
  }
  if (fs::exists(dir / "SKIPPED")) {
    *why = "SAM test models not written: " + read(dir / "SKIPPED");
    return "";
  }
  return dir.string();
#endif
}

}  // namespace robohop::models::testing

#define ROBOHOP_REQUIRE_SAM_MODELS(var)                       \
  std::string var;                                            \
  do {                                                        \
    std::string why_;                                         \
    var = robohop::models::testing::SamTestModels(&why_);     \
    if (var.empty()) GTEST_SKIP() << why_;                    \
  } while (0)
