// Helpers for robohop's tests.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace robohop::testing {

// A fresh empty directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// The ../shared folder beside the source tree (or $ROBOHOP_SHARED_DIR), or ""
// when absent. Use ROBOHOP_REQUIRE_SHARED() to skip a test without it.
std::string SharedDir();

// The message of the robohop::Error that `f` throws; "" when it throws none
// (another exception propagates).
std::string ErrorOf(const std::function<void()>& f);

}  // namespace robohop::testing

#define ROBOHOP_REQUIRE_SHARED(var)                                                   \
  const std::string var = ::robohop::testing::SharedDir();                            \
  if (var.empty()) GTEST_SKIP() << "../shared (test data) is absent; skipping test that needs it"
