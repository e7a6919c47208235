// A built-in synthetic image sequence for `robohop demo` and tests: textured
// objects (boxes, pillars, discs, posters, plant-like blobs, each with a
// distinct colour and pattern) on a floor and back wall, seen by a pinhole
// camera moving sideways and forward, with perspective scaling, simple
// shading and exact per-pixel occlusion. No downloads, deterministic per seed
// on every platform (std::mt19937 with hand-written distributions).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop::simulation {

struct DemoSequenceOptions {
  int frames = 24;        // number of images, [2, 100000]
  int width = 320;        // pixels, [64, 8192]
  int height = 240;       // pixels, [48, 8192]
  int objects = 14;       // textured objects in the scene, [1, 256]
  std::uint32_t seed = 1; // scene layout, colours and patterns
  // Also: frames * width * height <= 1e9 pixels (about 3 GB of images).

  // Returns false and says which field broke which rule.
  bool IsValid(std::string* error) const;
};

// Renders the sequence (BGR 8-bit images, height x width). The camera path
// is fixed (3 m sideways, 2.5 m forward from the first to the last frame), so
// more frames means smaller steps; with the defaults each step moves the
// view by a few pixels and objects enter and leave the view over the
// sequence. O(frames * width * height * objects). Throws robohop::Error on
// invalid options.
std::vector<cv::Mat> RenderDemoSequence(const DemoSequenceOptions& options);

// Ground-truth instance masks of the same sequence: one CV_32S image per
// frame, 0 = background (wall, floor), i + 1 = object i, matching the pixels
// of RenderDemoSequence(options) exactly. Throws robohop::Error on invalid
// options.
std::vector<cv::Mat> RenderDemoInstanceMasks(const DemoSequenceOptions& options);

}  // namespace robohop::simulation
