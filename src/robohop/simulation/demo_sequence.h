// A built-in synthetic image sequence for `robohop demo` and tests: textured
// objects (boxes, discs, posters with distinct colours and patterns) on a
// floor and back wall, seen by a camera moving sideways and forward, with
// perspective scaling and occlusion. No downloads, deterministic per seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop {

struct DemoSequenceOptions {
  int frames = 24;        // number of images, >= 2
  int width = 320;        // pixels, >= 64
  int height = 240;       // pixels, >= 48
  int objects = 14;       // textured objects in the scene, >= 1
  std::uint32_t seed = 1;

  bool IsValid(std::string* error) const;
};

// Renders the sequence (BGR 8-bit images). Throws robohop::Error on invalid
// options.
std::vector<cv::Mat> RenderDemoSequence(const DemoSequenceOptions& options);

}  // namespace robohop
