// Test-only: runs the robohop binary (ROBOHOP_BIN) with arguments and
// captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "robohop/testing/testing.h"

namespace robohop {

struct CliRun {
  int code = -1;
  std::string out, err;
  nlohmann::json Json() const { return nlohmann::json::parse(out); }
};

// `args` is appended to the binary's path as a shell command line; stdin is
// /dev/null; stderr goes through a file in `tmp`.
inline CliRun RunRobohop(const std::string& args, const testing::TempDir& tmp) {
  const std::string err_file = tmp.File("stderr.txt");
  const std::string cmd = std::string(ROBOHOP_BIN) + " " + args + " 2>" + err_file + " </dev/null";
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::stringstream ss;
  ss << std::ifstream(err_file).rdbuf();
  r.err = ss.str();
  return r;
}

}  // namespace robohop
