#include "robohop/simulation/illumination.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/simulation/sim_random.h"

namespace robohop::simulation {

bool IlluminationChange::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!(in(exposure, 0.0, 4.0) && exposure > 0)) return fail("exposure must be in (0, 4], got " + std::to_string(exposure));
  if (!in(gamma, 0.2, 5.0)) return fail("gamma must be in [0.2, 5], got " + std::to_string(gamma));
  for (double g : {gain_b, gain_g, gain_r}) {
    if (!in(g, 0.0, 4.0)) return fail("gain_b, gain_g and gain_r must be in [0, 4], got " + std::to_string(g));
  }
  if (!in(noise_sigma, 0.0, 64.0)) return fail("noise_sigma must be in [0, 64], got " + std::to_string(noise_sigma));
  if (!in(blur_sigma_px, 0.0, 20.0))
    return fail("blur_sigma_px must be in [0, 20], got " + std::to_string(blur_sigma_px));
  return true;
}

cv::Mat ApplyIllumination(const cv::Mat& bgr, const IlluminationChange& c, std::uint32_t image_index) {
  RequireValid(c, "illumination");
  Require(bgr.type() == CV_8UC3 && !bgr.empty(), "illumination: expected a BGR 8-bit image");
  // Per channel: exposure and cast in linear light (sRGB decoding is
  // approximated by gamma 2.2), then the extra gamma, back to 8 bits.
  const double gains[3] = {c.gain_b, c.gain_g, c.gain_r};
  cv::Mat lut(1, 256, CV_8UC3);
  for (int v = 0; v < 256; ++v) {
    for (int ch = 0; ch < 3; ++ch) {
      const double linear = std::pow(v / 255.0, 2.2) * c.exposure * gains[ch];
      const double encoded = std::pow(std::min(1.0, linear), 1.0 / 2.2);
      const double out = std::pow(encoded, c.gamma);
      lut.at<cv::Vec3b>(0, v)[ch] = cv::saturate_cast<std::uint8_t>(std::lround(out * 255.0));
    }
  }
  cv::Mat out;
  cv::LUT(bgr, lut, out);
  if (c.blur_sigma_px > 0) cv::GaussianBlur(out, out, cv::Size(), c.blur_sigma_px);
  if (c.noise_sigma > 0) {
    std::mt19937 rng(c.seed * 2654435761u ^ (image_index + 0x9e3779b9u));
    for (int y = 0; y < out.rows; ++y) {
      auto* row = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < out.cols * 3; x += 2) {
        // Box-Muller: two normal samples from two uniforms.
        const double u1 = std::max(1e-12, Uniform(rng, 0.0, 1.0));
        const double u2 = Uniform(rng, 0.0, 1.0);
        const double r = c.noise_sigma * std::sqrt(-2.0 * std::log(u1));
        row[x] = cv::saturate_cast<std::uint8_t>(std::lround(row[x] + r * std::cos(2 * std::numbers::pi * u2)));
        if (x + 1 < out.cols * 3)
          row[x + 1] = cv::saturate_cast<std::uint8_t>(std::lround(row[x + 1] + r * std::sin(2 * std::numbers::pi * u2)));
      }
    }
  }
  return out;
}

}  // namespace robohop::simulation
