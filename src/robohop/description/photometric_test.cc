#include "robohop/description/photometric.h"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/description/test_illumination.h"

namespace robohop {
namespace {

// A smooth colour image with texture and saturated and dark regions.
cv::Mat Scene() {
  cv::Mat img(120, 160, CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(30 + x, 60 + y, 40 + (x * y) % 150);
  cv::circle(img, {40, 40}, 20, {220, 200, 60}, cv::FILLED);
  cv::rectangle(img, {100, 70}, {150, 110}, {15, 20, 30}, cv::FILLED);
  return img;
}

using testing::ChangeGainsAndGamma;

double MeanAbsDifference(const cv::Mat& a, const cv::Mat& b) {
  const cv::Scalar m = cv::mean(cv::abs(cv::Mat_<cv::Vec3f>(a) - cv::Mat_<cv::Vec3f>(b)));
  return (m[0] + m[1] + m[2]) / 3;
}

TEST(PhotometricNormalization, DefaultsAreValidAndBadFieldsAreNamed) {
  std::string error;
  EXPECT_TRUE(PhotometricNormalizationOptions{}.IsValid(&error)) << error;
  auto bad = [&](auto change, const std::string& field) {
    PhotometricNormalizationOptions o;
    change(o);
    EXPECT_FALSE(o.IsValid(&error)) << field;
    EXPECT_NE(error.find(field), std::string::npos) << error;
    EXPECT_THROW(NormalizePhotometry(Scene(), o), Error);
  };
  bad([](auto& o) { o.low_percentile = 95; }, "low_percentile");
  bad([](auto& o) { o.high_percentile = 101; }, "high_percentile");
  bad([](auto& o) { o.target_median = 0; }, "target_median");
  bad([](auto& o) { o.target_log_spread = -1; }, "target_log_spread");
  bad([](auto& o) { o.dark_offset = 0; }, "dark_offset");
  EXPECT_THROW(NormalizePhotometry(cv::Mat(10, 10, CV_8UC1, cv::Scalar(3))), Error);
}

// A per-channel gain (darkening and a colour cast) and a gamma change move
// the image by 15 levels or more; after normalisation the two agree within a
// few levels (8-bit quantization of the darkened values, the dark offset).
TEST(PhotometricNormalization, UndoesPerChannelGainAndGamma) {
  const cv::Mat day = Scene();
  for (const auto& [gains, gamma] : {std::pair{cv::Vec3d(0.3, 0.25, 0.2), 1.0},
                                     std::pair{cv::Vec3d(1.0, 0.8, 0.55), 1.0},
                                     std::pair{cv::Vec3d(1.0, 1.0, 1.0), 1.6},
                                     std::pair{cv::Vec3d(0.5, 0.6, 0.7), 0.7}}) {
    const cv::Mat changed = ChangeGainsAndGamma(day, gains, gamma);
    EXPECT_GT(MeanAbsDifference(day, changed), 15) << gains << " " << gamma;
    EXPECT_LT(MeanAbsDifference(NormalizePhotometry(day), NormalizePhotometry(changed)), 6)
        << gains << " " << gamma;
  }
}

TEST(PhotometricNormalization, FlatImageIsOnlyWhiteBalanced) {
  const cv::Mat flat(8, 8, CV_8UC3, cv::Scalar(40, 80, 160));
  const cv::Mat out = NormalizePhotometry(flat);
  const cv::Vec3b target(100, 100, 100);  // each channel's median becomes target_median
  EXPECT_EQ(out.at<cv::Vec3b>(3, 3), target);
}

}  // namespace
}  // namespace robohop
