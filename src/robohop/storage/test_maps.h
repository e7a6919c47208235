// Test-only helpers of the storage tests: small synthetic maps with real RLE
// masks, prefixes of them (the state after saving the first frames), a
// field-by-field comparison, and raw SQL on a map file.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/core/map.h"

namespace robohop::storage_testing {

struct TestMapOptions {
  int frames = 4;           // >= 1
  int nodes_per_frame = 3;  // >= 1
  int width = 40;           // pixels
  int height = 30;          // pixels
  int descriptor_dim = 8;
  int clip_dim = 0;         // 0: no CLIP vectors
  // > 0: keypoints on every frame but the second (which gets none), with
  // 32-byte descriptors and segment indices -1 .. nodes_per_frame - 1.
  int keypoints_per_frame = 0;
  std::uint32_t seed = 7;
};

// A valid map whose edges are ordered as an incremental builder adds them:
// for each frame, its intra edges, then inter edges to the previous frame.
TopologicalMap MakeTestMap(const TestMapOptions& options);

// The map restricted to frames [0, frames): what was saved before appending.
TopologicalMap PrefixMap(const TopologicalMap& map, std::size_t frames);

// Adds a GoogleTest failure for every field that differs.
void ExpectMapsEqual(const TopologicalMap& expected, const TopologicalMap& actual);

// Runs `sql` on the file (created when missing) with a plain sqlite3
// connection; FAILs on error.
void ExecuteRawSql(const std::string& path, const std::string& sql);

// The first column of the first row of `sql` as text ("" when no row).
std::string QueryRawText(const std::string& path, const std::string& sql);

// Runs `f`, expecting a robohop::Error whose message contains every part.
template <class F>
void ExpectErrorContaining(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no robohop::Error thrown";
  } catch (const Error& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message \"" << e.what() << "\" lacks \"" << part << "\"";
  }
}

// The whole file as bytes.
std::string ReadFileBytes(const std::string& path);

}  // namespace robohop::storage_testing
