// Test-only: runs clip_reference.py (CLIP's rules in Python, beside this
// file) with /usr/bin/python3 and returns its output, or skips the test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace robohop::text::reference {

inline constexpr const char* kPython = "/usr/bin/python3";

// Runs `clip_reference.py ARGS` (ARGS already shell-quoted) and stores its
// stdout in *out. Returns "" on success, else why it could not run; a
// reason starting with "skip:" means the test should be skipped.
inline std::string RunClipReference(const std::string& args, std::string* out) {
  if (!std::filesystem::exists(kPython)) return std::string("skip: ") + kPython + " is absent";
  const std::string script = std::string(ROBOHOP_TEXT_SOURCE_DIR) + "/clip_reference.py";
  const std::string cmd = std::string(kPython) + " '" + script + "' " + args;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return "cannot run " + cmd;
  out->clear();
  std::array<char, 1 << 16> buf;
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out->append(buf.data(), n);
  const int status = pclose(pipe);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3) {
    return "skip: the Python 'regex' module is missing (install python3-regex, scripts/install_deps.sh)";
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return cmd + " failed (status " + std::to_string(status) + ")";
  return "";
}

}  // namespace robohop::text::reference

// Runs the reference into `out` (a std::string), skipping or failing the
// test when it cannot run.
#define ROBOHOP_CLIP_REFERENCE(args, out)                                              \
  do {                                                                                 \
    const std::string why_ = ::robohop::text::reference::RunClipReference(args, &(out)); \
    if (why_.rfind("skip:", 0) == 0) GTEST_SKIP() << why_.substr(6);                   \
    ASSERT_TRUE(why_.empty()) << why_;                                                 \
  } while (0)
