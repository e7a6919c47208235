#include "robohop/testing/testing.h"

#include "robohop/core/error.h"

#include <cstdlib>
#include <random>

namespace robohop::testing {
namespace fs = std::filesystem;

TempDir::TempDir() {
  std::random_device rd;
  for (;;) {
    path_ = fs::temp_directory_path() / ("robohop_test_" + std::to_string(rd()));
    if (fs::create_directory(path_)) break;
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string SharedDir() {
  if (const char* env = std::getenv("ROBOHOP_SHARED_DIR")) {
    if (fs::is_directory(fs::path(env) / "data")) return env;
    return "";
  }
  const fs::path p = fs::path(ROBOHOP_SOURCE_DIR) / ".." / "shared";
  std::error_code ec;
  if (fs::is_directory(p / "data", ec)) return fs::weakly_canonical(p, ec).string();
  return "";
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace robohop::testing
