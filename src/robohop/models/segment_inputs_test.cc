#include "robohop/models/segment_inputs.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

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

// Issue 31: the mask at the processing size, the image as it came (twice
// the size): the crop is cut from the big image with the box and mask
// scaled, exactly the crop of the same segment masked at the big size.
TEST(SegmentCrop, MaskAtTheProcessingSizeCutsFromTheFrameAsItCame) {
  cv::Mat big(120, 160, CV_8UC3);
  cv::randu(big, 0, 255);
  cv::Mat small;
  cv::resize(big, small, {80, 60}, 0, 0, cv::INTER_AREA);
  CropOptions o;
  o.fill = cv::Scalar(7, 7, 7);
  o.size = {64, 64};
  const cv::Mat crop = SegmentCrop(big, Rect({80, 60}, {30, 20, 20, 10}), o);
  const cv::Mat expected = SegmentCrop(big, Rect({160, 120}, {60, 40, 40, 20}), o);
  ASSERT_EQ(crop.size(), expected.size());
  EXPECT_EQ(cv::norm(crop, expected, cv::NORM_INF), 0);
  // ...and not the small image's crop stretched up.
  EXPECT_GT(cv::norm(crop, SegmentCrop(small, Rect({80, 60}, {30, 20, 20, 10}), o), cv::NORM_L1), 1000);
}

TEST(ModelSource, TheFrameAsItCameElseTheImage) {
  const cv::Mat image(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)), source(12, 16, CV_8UC3, cv::Scalar(4, 5, 6));
  EXPECT_EQ(ModelSource(image, source, "f").data, source.data);
  EXPECT_EQ(ModelSource(image, cv::Mat(), "f").data, image.data);
  try {
    ModelSource(image, cv::Mat(12, 16, CV_8UC1), "f.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "f.png: the frame as it came is not an 8-bit BGR image");
  }
}

}  // namespace
}  // namespace robohop::models
