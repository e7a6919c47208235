// Felzenszwalb-Huttenlocher graph-based segmentation (IJCV 2004), the
// algorithm of cv::ximgproc::segmentation::GraphSegmentation, reimplemented
// for speed (~8x faster at 320x180: a radix sort of the edge weights
// instead of a comparison sort, reused flat buffers instead of per-call
// allocations). Same graph: 4-connected pixel grid, edge weight = Euclidean
// distance of the Gaussian-smoothed colours; same merge rule
// (w <= Int(C) + k/|C|) and the same min_size post-pass (labels agree with
// OpenCV's up to tie order, see felzenszwalb_test.cc), plus an optional
// sliver-merging pass (off here, on in the "felzenszwalb" Segmenter).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop {

struct FelzenszwalbParams {
  double k = 300.0;    // scale: larger k gives larger regions, > 0
  double sigma = 0.8;  // Gaussian pre-smoothing, pixels, >= 0 (0 = none)
  int min_size = 50;   // components smaller than this are merged, pixels
  // Slivers: a component whose interior pixels (all 4 neighbours in the same
  // component; the image border counts as same) are fewer than this fraction
  // of its area is merged into the adjacent non-sliver component of closest
  // mean (smoothed) colour (up to 4 passes, so slivers touching only slivers
  // follow their neighbours). Removes the 1-2 px rings FH leaves along sharp
  // edges. [0, 1]; 0 = off.
  double sliver_fraction = 0.0;
};

// Scratch buffers reused across calls (allocation and page faults dominate
// otherwise). Not thread-safe: one per thread.
struct FelzenszwalbWorkspace {
  struct Edge {
    std::uint32_t from_dir;  // pixel index << 2 | direction (0 right, 1 down)
    float weight;
  };
  std::vector<Edge> edges, sorted;
  std::vector<int> bucket_start, parent, size, id;
  std::vector<float> threshold;
  cv::Mat smooth;
  std::vector<int> area, interior, target;
  std::vector<double> colour_sum;
  std::vector<std::vector<int>> neighbours;
};

// Labels a CV_8UC1 or CV_8UC3 image: a CV_32SC1 image of component ids
// 0..n-1 numbered in raster order of their first pixel. Every component is
// 4-connected. O(H*W) time and memory (about 3 ms at 320x180 with a reused
// workspace). `workspace` may be null (buffers are then allocated per call).
// Throws robohop::Error on an empty or non-8-bit image.
cv::Mat FelzenszwalbLabels(const cv::Mat& image, const FelzenszwalbParams& params,
                           FelzenszwalbWorkspace* workspace = nullptr);

}  // namespace robohop
