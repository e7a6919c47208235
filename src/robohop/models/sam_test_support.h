// Test-only: writes the SAM / FastSAM stand-in model folders once per test
// process family by running tools/export/make_sam_test_models.py with
// /usr/bin/python3 (into the temp directory, keyed by the scripts' mtimes),
// or says why not: skipped when a requirement is absent (no libtorch build,
// no python, no torch in python: the script then writes SKIPPED and exits
// 0), a failure when the script exits non-zero or writes no models (a bug).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "robohop/models/runtime.h"

namespace robohop::models::testing {

// *broken (when given): the "" answer is a defect to fail on, not an
// absent requirement to skip for.
inline std::string SamTestModels(std::string* why, bool* broken = nullptr) {
  if (broken) *broken = false;
#ifndef ROBOHOP_SOURCE_DIR
  *why = "ROBOHOP_SOURCE_DIR is not defined for this test (its CMakeLists must define it)";
  if (broken) *broken = true;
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
      // Without torch the script writes SKIPPED and exits 0: non-zero is a bug.
      const std::string how = WIFEXITED(rc) ? "exited with status " + std::to_string(WEXITSTATUS(rc))
                                            : "failed (wait status " + std::to_string(rc) + ")";
      *why = "make_sam_test_models.py " + tmp.string() + " " + how + ": " + read(tmp / "log.txt");
      if (broken) *broken = true;
      std::error_code ec;
      fs::remove_all(tmp, ec);  // the next run tries again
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
  for (const char* m : {"sam_tiny", "sam_bad_decoder", "sam_bad_encoder", "fastsam_tiny", "fastsam_bad"}) {
    if (!fs::exists(dir / m / "model.json")) {
      *why = (dir / m / "model.json").string() +
             " is missing although make_sam_test_models.py succeeded without writing SKIPPED";
      if (broken) *broken = true;
      return "";
    }
  }
  return dir.string();
#endif
}

}  // namespace robohop::models::testing

#define ROBOHOP_REQUIRE_SAM_MODELS(var)                       \
  std::string var;                                            \
  do {                                                        \
    std::string why_;                                         \
    bool broken_ = false;                                     \
    var = robohop::models::testing::SamTestModels(&why_, &broken_); \
    if (var.empty() && broken_) GTEST_FAIL() << why_;         \
    if (var.empty()) GTEST_SKIP() << why_;                    \
  } while (0)
