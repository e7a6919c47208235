// Test-only reference: a naive bilinear resize with half-pixel centres,
// clamped at the borders, the scale computed in float as torch does
// (F.interpolate(mode="bilinear", align_corners=False); cv::resize
// INTER_LINEAR when upscaling). Independent of the implementation tested.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace robohop::models::test_util {

inline std::vector<double> NaiveBilinear(const std::vector<double>& in, int ih, int iw, int oh,
                                         int ow) {
  auto idx = [](int o, int in_len, int out_len, int& i0, int& i1, double& l1) {
    double src = static_cast<float>(in_len) / out_len * (o + 0.5) - 0.5;
    if (src < 0) src = 0;
    i0 = std::min(static_cast<int>(src), in_len - 1);
    i1 = std::min(i0 + 1, in_len - 1);
    l1 = src - i0;
  };
  std::vector<double> out(static_cast<std::size_t>(oh) * ow);
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      int y0, y1, x0, x1;
      double ly, lx;
      idx(y, ih, oh, y0, y1, ly);
      idx(x, iw, ow, x0, x1, lx);
      out[y * ow + x] = (1 - ly) * ((1 - lx) * in[y0 * iw + x0] + lx * in[y0 * iw + x1]) +
                        ly * ((1 - lx) * in[y1 * iw + x0] + lx * in[y1 * iw + x1]);
    }
  return out;
}

}  // namespace robohop::models::test_util
