// Test-only: where the tiny test models (tools/export/make_test_models.py,
// written at build time into ROBOHOP_TEST_MODELS_DIR) are, or why not.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace robohop::testing {

// The test models folder `dir`, or "" with *why set. *broken says whether
// that is a defect to fail on rather than a missing requirement to skip
// for: make_test_models.py writes SKIPPED when this python has no torch, so
// a folder with neither SKIPPED nor the models is a broken build.
inline std::string TestModelsDirAt(const std::string& dir, std::string* why, bool* broken) {
  *broken = false;
  std::ifstream skipped(dir + "/SKIPPED");
  if (skipped) {
    std::stringstream s;
    s << skipped.rdbuf();
    *why = "tiny test models not written: " + s.str();
    return "";
  }
  if (!std::filesystem::exists(dir + "/clip_tiny/model.json")) {
    *why = dir + " holds neither the test models (clip_tiny/model.json) nor a SKIPPED file saying why "
           "not: make_test_models.py did not run or failed (build target robohop_test_models)";
    *broken = true;
    return "";
  }
  return dir;
}

// The same for ROBOHOP_TEST_MODELS_DIR; a test built without it is broken.
inline std::string TestModelsDir(std::string* why, bool* broken) {
#ifndef ROBOHOP_TEST_MODELS_DIR
  *why = "ROBOHOP_TEST_MODELS_DIR is not defined for this test (its CMakeLists must define it)";
  *broken = true;
  return "";
#else
  return TestModelsDirAt(ROBOHOP_TEST_MODELS_DIR, why, broken);
#endif
}

}  // namespace robohop::testing

// GTEST_SKIP when libtorch is disabled or python3 has no torch (SKIPPED);
// a failure when the models should be there and are not; sets `var` to the
// models folder.
#define ROBOHOP_REQUIRE_TEST_MODELS(var)                                     \
  std::string var;                                                           \
  do {                                                                       \
    if (!robohop::models::TorchEnabled())                                    \
      GTEST_SKIP() << robohop::models::TorchDisabledMessage();               \
    std::string why_;                                                        \
    bool broken_ = false;                                                    \
    var = robohop::testing::TestModelsDir(&why_, &broken_);                  \
    if (var.empty() && broken_) GTEST_FAIL() << why_;                        \
    if (var.empty()) GTEST_SKIP() << why_;                                   \
  } while (0)
