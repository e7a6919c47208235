// Test-only helpers: small synthetic maps for the module tests (graph,
// planning, storage, visualization, ...). Not part of the library.
//  - RandomMap: nodes at random positions with random descriptors, no
//    masks, no edges (graph and planning tests);
//  - AddFrame / AddSegment / AddRect / AddDisc / FinishMap: a map built by
//    hand from masks (visualization tests), GradientImage a test image;
//  - MakeTestMap: a valid map with real RLE masks, edges, optional CLIP
//    vectors and keypoints, PrefixMap, ExpectMapsEqual, and raw SQL on a map
//    file (storage tests).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "robohop/core/error.h"
#include "robohop/core/map.h"

namespace robohop::testing {

// A map with frames of the given sizes, nodes at uniform random pixel
// positions in [0, 640) x [0, 480), and random l2-normalized descriptors of
// `dims` columns (0: no descriptor columns). No masks, no edges.
TopologicalMap RandomMap(const std::vector<int>& frame_sizes, int dims, std::uint32_t seed);

// Appends a frame of `size` (source_path empty: a generated frame).
FrameId AddFrame(TopologicalMap& map, cv::Size size);
// Appends a node for `mask` (CV_8U, non-zero inside) to the last frame.
NodeId AddSegment(TopologicalMap& map, const cv::Mat& mask);
// A node for a filled rectangle / disc (clipped to the last frame).
NodeId AddRect(TopologicalMap& map, cv::Rect rect);
NodeId AddDisc(TopologicalMap& map, cv::Point centre, int radius);
// Gives every node a unit descriptor so that the map validates.
void FinishMap(TopologicalMap& map);
// A textured BGR test image (smooth gradients, deterministic).
cv::Mat GradientImage(cv::Size size);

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
  // > 0: the frames split into this many contiguous sessions (frame f in
  // session f * sessions / frames) with records (ids from the seed, names
  // "session-<s>", the map's descriptors and build options); the edges
  // between the last frame of one and the first of the next are
  // cross-session, with inliers 10 + k. 0: no session records.
  int sessions = 0;
  std::uint32_t seed = 7;
};

// A valid map with real RLE masks whose edges are ordered as an incremental
// builder adds them: for each frame, its intra edges, then inter edges to
// the previous frame.
TopologicalMap MakeTestMap(const TestMapOptions& options);

// The map restricted to frames [0, frames): what was saved before appending.
TopologicalMap PrefixMap(const TopologicalMap& map, std::size_t frames);

// Adds a GoogleTest failure for every field that differs.
void ExpectMapsEqual(const TopologicalMap& expected, const TopologicalMap& actual);

// Runs `sql` on the file (created when missing) with a plain sqlite3
// connection; FAILs on error.
void ExecuteRawSql(const std::string& path, const std::string& sql);

// Rewrites a map file robohop wrote (schema 3) as robohop wrote schema 2
// (no sessions or stale_nodes table, no frames.session or edges.inliers
// column, edge types 0-1) or, for `version` 1, schema 1 (also no keypoints).
void MakeOldSchema(const std::string& path, int version);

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

}  // namespace robohop::testing
