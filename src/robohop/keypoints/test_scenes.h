// Test-only: textured synthetic scenes for keypoint tests (random filled
// shapes, slightly blurred, so every region has corners and blobs), views
// into them, and rectangular segments.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/rle.h"
#include "robohop/core/types.h"

namespace robohop::keypoints::testing {

inline cv::Mat Texture(int width, int height, std::uint64_t seed, int shapes = 400) {
  cv::RNG rng(seed);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int i = 0; i < shapes; ++i) {
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
    const cv::Point c(rng.uniform(0, width), rng.uniform(0, height));
    if (i % 2)
      cv::circle(img, c, rng.uniform(2, 10), colour, cv::FILLED);
    else
      cv::rectangle(img, c, c + cv::Point(rng.uniform(3, 16), rng.uniform(3, 16)), colour, cv::FILLED);
  }
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
  return img;
}

// The part of `scene` a camera sees whose window starts at column `x0`.
inline cv::Mat View(const cv::Mat& scene, int x0, int width) {
  return scene(cv::Rect(x0, 0, width, scene.rows)).clone();
}

// A segment covering `r` (clipped to the image).
inline Segment RectSegment(cv::Size size, cv::Rect r) {
  cv::Mat m(size, CV_8U, cv::Scalar(0));
  m(r & cv::Rect(0, 0, size.width, size.height)).setTo(255);
  return MakeSegment(EncodeMask(m));
}

}  // namespace robohop::keypoints::testing
