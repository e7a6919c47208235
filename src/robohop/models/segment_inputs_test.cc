#include "robohop/models/segment_inputs.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/core/rle.h"

namespace robohop::models {
namespace {

Segment Rect(cv::Size size, cv::Rect r) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  m(r).setTo(255);
  return MakeSegment(EncodeMask(m));
}

TEST(PatchWeights, FractionOfEachCellCovered) {
  const cv::Size size(40, 20);  // grid 2 x 4 of 10 px cells
  const std::vector<Segment> segs = {Rect(size, {20, 10, 10, 10}), Rect(size, {0, 0, 5, 10}),
                                     Rect(size, {0, 0, 40, 20})};
  const Matrix w = PatchWeights(segs, size, 2, 4);
  ASSERT_EQ(w.rows(), 3);
  ASSERT_EQ(w.cols(), 8);
  for (int c = 0; c < 8; ++c) {
    EXPECT_NEAR(w(0, c), c == 1 * 4 + 2 ? 1.f : 0.f, 1e-6) << c;
    EXPECT_NEAR(w(1, c), c == 0 ? 0.5f : 0.f, 1e-6) << c;
    EXPECT_NEAR(w(2, c), 1.f, 1e-6) << c;
  }
}

TEST(PatchWeights, RejectsAMaskOfAnotherSize) {
  EXPECT_THROW(PatchWeights({Rect({10, 10}, {0, 0, 2, 2})}, {20, 10}, 1, 2), robohop::Error);
}

TEST(PoolPatchFeatures, WeightedMeanThenUnitNorm) {
  Matrix w(1, 2);
  w << 1, 3;
  Matrix f(2, 2);
  f << 4, 0, 0, 4;
  const Matrix p = PoolPatchFeatures(w, f);
  // (1*[4,0] + 3*[0,4]) / 4 = [1, 3] -> unit norm
  EXPECT_NEAR(p(0, 0), 1 / std::sqrt(10.f), 1e-6);
  EXPECT_NEAR(p(0, 1), 3 / std::sqrt(10.f), 1e-6);
  EXPECT_THROW(PoolPatchFeatures(w, Matrix(3, 2)), robohop::Error);
}

TEST(SegmentCrop, MasksBackgroundPadsAndSquares) {
  cv::Mat image(60, 80, CV_8UC3, cv::Scalar(0, 255, 0));  // green everywhere
  const Segment s = Rect(image.size(), {30, 20, 20, 10});
  image(cv::Rect(30, 20, 20, 10)).setTo(cv::Scalar(0, 0, 255));  // the segment is red
  CropOptions o;
  o.padding = 0.5;  // side = 20 * 2 = 40, centred on (40, 25)
  o.fill = cv::Scalar(7, 7, 7);
  o.size = {40, 40};
  const cv::Mat crop = SegmentCrop(image, s, o);
  ASSERT_EQ(crop.size(), cv::Size(40, 40));
  EXPECT_EQ(crop.at<cv::Vec3b>(20, 20), cv::Vec3b(0, 0, 255));  // centre: the segment
  EXPECT_EQ(crop.at<cv::Vec3b>(2, 2), cv::Vec3b(7, 7, 7));      // green outside the mask: filled
  // the red block spans x 30..50 -> crop columns 10..30, rows 20..30 -> 15..25
  EXPECT_EQ(crop.at<cv::Vec3b>(16, 11), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(crop.at<cv::Vec3b>(13, 11), cv::Vec3b(7, 7, 7));
}

TEST(SegmentCrop, OutsideTheImageIsFill) {
  cv::Mat image(20, 20, CV_8UC3, cv::Scalar(255, 255, 255));
  const Segment s = Rect(image.size(), {0, 0, 20, 20});
  CropOptions o;
  o.padding = 0.5;  // 40 px square from -10
  o.fill = cv::Scalar(1, 2, 3);
  o.size = {40, 40};
  const cv::Mat crop = SegmentCrop(image, s, o);
  EXPECT_EQ(crop.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
  EXPECT_EQ(crop.at<cv::Vec3b>(20, 20), cv::Vec3b(255, 255, 255));
}

}  // namespace
}  // namespace robohop::models
