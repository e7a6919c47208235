// Test-only: runs the robohop binary (ROBOHOP_BIN) with arguments and
// captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <csignal>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "robohop/testing/testing.h"

namespace robohop {

struct CliRun {
  int code = -1;        // exit code; -1 when killed by a signal
  bool killed = false;  // by a signal (SIGKILL of the fault-injection hook)
  std::string out, err;
  nlohmann::json Json() const { return nlohmann::json::parse(out); }
};

// `args` is appended to the binary's path as a shell command line; stdin is
// /dev/null; stderr goes through a file in `tmp`.
inline CliRun RunRobohop(const std::string& args, const testing::TempDir& tmp);

// The same with environment assignments ("A=1 B=2", may be empty) before
// the command, e.g. the fault-injection variables of core/fault_point.h.
inline CliRun RunRobohopWithEnv(const std::string& env, const std::string& args,
                                const testing::TempDir& tmp) {
  const std::string err_file = tmp.File("stderr.txt");
  const std::string cmd = (env.empty() ? std::string() : "env " + env + " ") +
                          std::string(ROBOHOP_BIN) + " " + args + " 2>" + err_file + " </dev/null";
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) r.out.append(buf, n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  // The robohop process's own death by a signal; the shell reports 128 + N.
  r.killed = !WIFEXITED(status) || r.code == 128 + SIGKILL;
  if (r.killed) r.code = -1;
  std::stringstream ss;
  ss << std::ifstream(err_file).rdbuf();
  r.err = ss.str();
  return r;
}

inline CliRun RunRobohop(const std::string& args, const testing::TempDir& tmp) {
  return RunRobohopWithEnv("", args, tmp);
}

}  // namespace robohop
