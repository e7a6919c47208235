// Synthetic changes of illumination and imaging applied to real images
// (issue 14: develop illumination robustness without tuning on night data):
// exposure, gamma, a colour cast, sensor noise and blur, seeded.
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace robohop::simulation {

struct IlluminationChange {
  double exposure = 1.0;     // multiplies linear intensity; < 1 darkens, (0, 4]
  double gamma = 1.0;        // v -> v^gamma on [0, 1] values after exposure, [0.2, 5]
  double gain_b = 1.0;       // per-channel colour cast (B, G, R), each [0, 4]
  double gain_g = 1.0;
  double gain_r = 1.0;
  double noise_sigma = 0.0;  // Gaussian sensor noise, standard deviation in 8-bit levels, [0, 64]
  double blur_sigma_px = 0.0;  // Gaussian blur, pixels, [0, 20]
  std::uint32_t seed = 1;    // noise seed; image i uses (seed, i)

  // Returns false and names the field at fault.
  bool IsValid(std::string* error) const;
};

// `bgr` (CV_8UC3) under `change`; image_index varies the noise between the
// images of one sequence. Deterministic for (change, image_index) on every
// platform. Throws robohop::Error for invalid options or another image type.
cv::Mat ApplyIllumination(const cv::Mat& bgr, const IlluminationChange& change, std::uint32_t image_index);

}  // namespace robohop::simulation
