// Test-only: where the tiny test models (tools/export/make_test_models.py,
// written at build time into ROBOHOP_TEST_MODELS_DIR) are, or why not.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace robohop::testing {

// The test models folder, or "" with *why set (no torch in python, or a
// build without libtorch).
inline std::string TestModelsDir(std::string* why) {
#ifndef ROBOHOP_TEST_MODELS_DIR
  *why = "ROBOHOP_TEST_MODELS_DIR is not defined for this test";
  return "";
#else
  const std::string dir = ROBOHOP_TEST_MODELS_DIR;
  std::ifstream skipped(dir + "/SKIPPED");
  if (skipped) {
    std::stringstream s;
    s << skipped.rdbuf();
    *why = "tiny test models not written: " + s.str();
    return "";
  }
  if (!std::filesystem::exists(dir + "/clip_tiny/model.json")) {
    *why = dir + " holds no test models (build target robohop_test_models)";
    return "";
  }
  return dir;
#endif
}

}  // namespace robohop::testing

// GTEST_SKIP unless libtorch is enabled and the test models exist; sets
// `var` to the models folder.
#define ROBOHOP_REQUIRE_TEST_MODELS(var)                                     \
  std::string var;                                                           \
  do {                                                                       \
    if (!robohop::models::TorchEnabled())                                    \
      GTEST_SKIP() << robohop::models::TorchDisabledMessage();               \
    std::string why_;                                                        \
    var = robohop::testing::TestModelsDir(&why_);                            \
    if (var.empty()) GTEST_SKIP() << why_;                                   \
  } while (0)
