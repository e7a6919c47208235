#include "robohop/simulation/illumination.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"

namespace robohop::simulation {
namespace {

cv::Mat Gradient() {
  cv::Mat m(48, 64, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 4, y * 5, (x + y) * 2);
  return m;
}

TEST(Illumination, TheIdentityChangesNothing) {
  const cv::Mat img = Gradient();
  EXPECT_EQ(cv::norm(ApplyIllumination(img, {}, 0), img, cv::NORM_INF), 0);
}

TEST(Illumination, DarkeningKeepsTheOrderOfIntensities) {
  const cv::Mat img = Gradient();
  IlluminationChange dark;
  dark.exposure = 0.1;
  const cv::Mat out = ApplyIllumination(img, dark, 0);
  EXPECT_LT(cv::mean(out)[0], 0.5 * cv::mean(img)[0]);
  // Monotonic: a brighter input pixel is never darker in the output.
  for (int x = 1; x < img.cols; ++x) EXPECT_GE(out.at<cv::Vec3b>(0, x)[0], out.at<cv::Vec3b>(0, x - 1)[0]);
  // 0.1 linear exposure is about 0.1^(1/2.2) = 0.35 of the encoded value.
  EXPECT_NEAR(out.at<cv::Vec3b>(0, 63)[0], 252 * std::pow(0.1, 1 / 2.2), 2.0);
}

TEST(Illumination, ColourCastScalesChannelsApart) {
  cv::Mat grey(8, 8, CV_8UC3, cv::Scalar(128, 128, 128));
  IlluminationChange warm;
  warm.gain_b = 0.5;
  warm.gain_r = 1.5;
  const cv::Vec3b p = ApplyIllumination(grey, warm, 0).at<cv::Vec3b>(0, 0);
  EXPECT_LT(p[0], 128);
  EXPECT_EQ(p[1], 128);
  EXPECT_GT(p[2], 128);
}

TEST(Illumination, NoiseIsSeededPerImageWithTheGivenSpread) {
  cv::Mat grey(100, 100, CV_8UC3, cv::Scalar(128, 128, 128));
  IlluminationChange noisy;
  noisy.noise_sigma = 8;
  const cv::Mat a = ApplyIllumination(grey, noisy, 3), b = ApplyIllumination(grey, noisy, 3);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, ApplyIllumination(grey, noisy, 4), cv::NORM_INF), 0);
  noisy.seed = 2;
  EXPECT_GT(cv::norm(a, ApplyIllumination(grey, noisy, 3), cv::NORM_INF), 0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a.reshape(1), mean, stddev);
  EXPECT_NEAR(mean[0], 128, 0.5);
  EXPECT_NEAR(stddev[0], 8, 0.4);
}

TEST(Illumination, BlurSmooths) {
  cv::Mat checker(48, 64, CV_8UC3);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) checker.at<cv::Vec3b>(y, x) = ((x + y) & 1) ? cv::Vec3b(255, 255, 255) : cv::Vec3b(0, 0, 0);
  IlluminationChange blur;
  blur.blur_sigma_px = 2;
  cv::Scalar m0, s0, m1, s1;
  cv::meanStdDev(checker, m0, s0);
  cv::meanStdDev(ApplyIllumination(checker, blur, 0), m1, s1);
  EXPECT_LT(s1[0], 0.2 * s0[0]);
}

TEST(Illumination, InvalidChangesAreRefusedNamingTheField) {
  std::string error;
  IlluminationChange c;
  c.exposure = 0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("exposure"), std::string::npos);
  c = {};
  c.gamma = NAN;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("gamma"), std::string::npos);
  c = {};
  c.noise_sigma = 100;
  EXPECT_THROW(ApplyIllumination(Gradient(), c, 0), Error);
  EXPECT_THROW(ApplyIllumination(cv::Mat(4, 4, CV_8UC1), {}, 0), Error);
}

}  // namespace
}  // namespace robohop::simulation
