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

#include "robohop/core/fields.h"

namespace robohop::simulation {

struct DemoSequenceOptions {
  int frames = 24;        // number of images
  int width = 320;        // pixels
  int height = 240;       // pixels
  int objects = 14;       // textured objects in the scene
  std::uint32_t seed = 1; // scene layout, colours and patterns

  // The fields, once (core/fields.h); `robohop demo`'s flags are derived.
  template <class V>
  void Describe(V& v) {
    v(frames, {.name = "frames", .range = fields::In(2, 100000), .unit = "frames", .doc = "number of images"});
    v(width, {.name = "width", .range = fields::In(64, 8192), .unit = "px", .doc = "image width"});
    v(height, {.name = "height", .range = fields::In(48, 8192), .unit = "px", .doc = "image height"});
    v(objects, {.name = "objects", .range = fields::In(1, 256), .doc = "textured objects in the scene"});
    v(seed, {.name = "seed", .doc = "scene layout, colours and patterns"});
  }
  // The declared ranges (CheckRanges), then frames * width * height <= 1e9
  // pixels (about 3 GB of images). Returns false and says which field broke
  // which rule.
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
