// Shared by the fuzz targets: the loaders under test read files, so each
// input is written to one per-process file in /dev/shm (or $TMPDIR) first.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "robohop/core/error.h"

namespace robohop::fuzz {

// Path of this process's input file with the given suffix, e.g. ".json".
inline std::string InputPath(const char* suffix) {
  const char* dir = std::getenv("ROBOHOP_FUZZ_TMP");
  std::string base = dir ? dir : "/dev/shm";
  if (access(base.c_str(), W_OK) != 0) base = "/tmp";
  return base + "/robohop_fuzz_" + std::to_string(getpid()) + suffix;
}

// Writes the input bytes to InputPath(suffix) and returns the path.
inline std::string WriteInput(const std::uint8_t* data, std::size_t size, const char* suffix) {
  const std::string path = InputPath(suffix);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

// Runs `body`; robohop::Error is the expected refusal of bad input. Any
// other exception escaping is a bug: libFuzzer reports the abort.
template <typename F>
void ExpectOnlyRobohopErrors(F&& body) {
  try {
    body();
  } catch (const robohop::Error&) {
  }
}

}  // namespace robohop::fuzz
