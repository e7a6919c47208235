// Bilinear resampling as PyTorch's F.interpolate(mode="bilinear",
// align_corners=False) computes it, written as per-axis tap tables so that
// two successive resizes (SAM: 256 -> 1024, crop, -> image size) compose
// into one exact table, and so that only the part of a mask that can cross
// a threshold is computed. Torch-free.
//
// Exactness of the region shortcut: every output value is a convex
// combination of input values (weights >= 0, sum 1), so an output pixel
// whose taps all lie below `low` is itself below `low`.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop::models::sam {

// Output index -> up to 4 consecutive input indices [start, start+count).
struct LinearTaps {
  int start = 0;
  int count = 0;
  float weight[4] = {0, 0, 0, 0};
};

// Table of F.interpolate(size=out) along one axis of length `in`
// (align_corners=False, source index clamped at 0, 2 taps).
std::vector<LinearTaps> LinearTable(int in, int out);
// The first `keep` entries of `table` (a crop after the resize).
std::vector<LinearTaps> Truncate(std::vector<LinearTaps> table, int keep);
// outer(inner(x)): `outer` indexes the outputs of `inner`.
std::vector<LinearTaps> Compose(const std::vector<LinearTaps>& outer,
                                const std::vector<LinearTaps>& inner);

// A thresholded resample of one float map: counts of output values above
// `high` and above `low` (low <= high), and the binary mask (1 where value >
// `mid`) inside `region` (output pixels whose taps reach an input value >
// `low`; everything outside is below `low`). Region origin (x0, y0) in
// output coordinates; an empty region means nothing exceeded `low`.
struct ThresholdedMap {
  std::int64_t count_high = 0;
  std::int64_t count_mid = 0;
  std::int64_t count_low = 0;
  int x0 = 0, y0 = 0;
  cv::Mat region;  // CV_8U, 0/1
};

// `map` is in_h x in_w row-major; ty has out_h entries over in_h, tx has
// out_w entries over in_w. `scratch` is reused between calls.
ThresholdedMap ResampleThreshold(const float* map, int in_h, int in_w,
                                 const std::vector<LinearTaps>& ty,
                                 const std::vector<LinearTaps>& tx, float low, float mid,
                                 float high, std::vector<float>* scratch);

}  // namespace robohop::models::sam
