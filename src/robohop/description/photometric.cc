#include "robohop/description/photometric.h"

#include <array>
#include <cmath>
#include <cstdint>

#include "robohop/core/error.h"

namespace robohop {

bool PhotometricNormalizationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "PhotometricNormalizationOptions." + m;
    return false;
  };
  if (!(low_percentile >= 0 && low_percentile < high_percentile && high_percentile <= 100))
    return fail("low_percentile and high_percentile must satisfy 0 <= low < high <= 100");
  if (!(target_median > 0 && target_median < 255)) return fail("target_median must be in (0, 255)");
  if (!(target_log_spread > 0 && std::isfinite(target_log_spread)))
    return fail("target_log_spread must be > 0");
  if (!(dark_offset >= 0.5 && dark_offset <= 64)) return fail("dark_offset must be in [0.5, 64]");
  return true;
}

namespace {
// The 8-bit value at `percentile` of a 256-bin histogram of `total` values.
int Percentile(const std::array<std::size_t, 256>& histogram, std::size_t total, double percentile) {
  const double rank = percentile / 100.0 * static_cast<double>(total);
  std::size_t seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += histogram[v];
    if (static_cast<double>(seen) >= rank && seen > 0) return v;
  }
  return 255;
}
}  // namespace

cv::Mat NormalizePhotometry(const cv::Mat& bgr, const PhotometricNormalizationOptions& o) {
  cv::Mat out;
  cv::LUT(bgr, PhotometricLut(bgr, o), out);
  return out;
}

cv::Mat PhotometricLut(const cv::Mat& bgr, const PhotometricNormalizationOptions& o) {
  RequireValid(o, "photometric normalisation");
  Require(!bgr.empty() && bgr.type() == CV_8UC3, "photometric normalisation: expected a BGR 8-bit image");
  std::array<std::array<std::size_t, 256>, 3> histograms{};
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* p = bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3)
      for (int c = 0; c < 3; ++c) ++histograms[c][p[c]];
  }
  const std::size_t total = bgr.total();
  auto log_level = [&](int v) { return std::log(v + o.dark_offset); };
  std::array<double, 3> median{};
  double spread = 0;
  for (int c = 0; c < 3; ++c) {
    median[c] = log_level(Percentile(histograms[c], total, 50));
    spread += (log_level(Percentile(histograms[c], total, o.high_percentile)) -
               log_level(Percentile(histograms[c], total, o.low_percentile))) / 3;
  }
  // A flat image has no contrast to normalise: keep its own slope.
  const double slope = spread > 1e-6 ? o.target_log_spread / spread : 1.0;
  const double target = std::log(o.target_median + o.dark_offset);
  cv::Mat lut(1, 256, CV_8UC3);
  for (int v = 0; v < 256; ++v)
    for (int c = 0; c < 3; ++c) {
      const double out = std::exp(target + slope * (log_level(v) - median[c])) - o.dark_offset;
      lut.at<cv::Vec3b>(0, v)[c] = cv::saturate_cast<std::uint8_t>(std::lround(out));
    }
  return lut;
}

}  // namespace robohop
