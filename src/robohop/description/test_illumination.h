// Test-only: a global change of exposure, white balance and gamma, v_c ->
// 255 min(1, k_c v_c / 255)^gamma per channel (B, G, R gains k), the change
// NormalizePhotometry and the classical-illum describer are meant to undo.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

namespace robohop::testing {

inline cv::Mat ChangeGainsAndGamma(const cv::Mat& bgr, cv::Vec3d gains, double gamma) {
  cv::Mat lut(1, 256, CV_8UC3);
  for (int v = 0; v < 256; ++v)
    for (int c = 0; c < 3; ++c)
      lut.at<cv::Vec3b>(0, v)[c] = cv::saturate_cast<std::uint8_t>(
          std::lround(255 * std::pow(std::min(1.0, gains[c] * v / 255.0), gamma)));
  cv::Mat out;
  cv::LUT(bgr, lut, out);
  return out;
}

}  // namespace robohop::testing
