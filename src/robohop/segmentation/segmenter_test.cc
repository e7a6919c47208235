#include "robohop/segmentation/segmenter.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/segmentation/label_segments.h"

namespace robohop {
namespace {

std::string ErrorOf(const SegmenterOptions& o) {
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  return error;
}

TEST(SegmenterOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(SegmenterOptions{}.IsValid(&error)) << error;
  SegmenterOptions coco;
  coco.method = SegmenterMethod::kCocoRle;
  coco.masks_dir = "/some/dir";
  EXPECT_TRUE(coco.IsValid(&error)) << error;
}

// The methods' names are declared once (kSegmenterMethodNames): each reads
// back as itself, another name is refused listing the choices, and
// caller-masks (a map's record) is read but no choice.
TEST(SegmenterMethod, EveryDeclaredNameRoundTripsAndOthersAreRefusedWithTheChoices) {
  for (const auto& n : kSegmenterMethodNames) {
    EXPECT_EQ(fields::ParseEnum<SegmenterMethod>(n.name, "--segmenter"), n.value) << n.name;
    EXPECT_STREQ(fields::NameOf(n.value), n.name);
  }
  EXPECT_EQ(fields::EnumChoices<SegmenterMethod>(), "felzenszwalb|coco-rle|sam|fastsam");
  try {
    fields::ParseEnum<SegmenterMethod>("sam9", "--segmenter");
    ADD_FAILURE() << "sam9 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--segmenter: felzenszwalb, coco-rle, sam or fastsam, got 'sam9'");
  }
  SegmenterOptions o;
  o.method = SegmenterMethod::kCallerMasks;
  EXPECT_EQ(ErrorOf(o), "method must be felzenszwalb, coco-rle, sam or fastsam, got 'caller-masks'");
  EXPECT_THROW(CreateSegmenter(o), Error);
}

TEST(SegmenterOptions, EachBadFieldIsNamed) {
  SegmenterOptions o;
  o.min_area_fraction = -0.1;
  EXPECT_NE(ErrorOf(o).find("min_area_fraction"), std::string::npos);
  o.min_area_fraction = 1.0;
  EXPECT_NE(ErrorOf(o).find("min_area_fraction"), std::string::npos);
  o = {};
  o.felzenszwalb_k = 0;
  EXPECT_NE(ErrorOf(o).find("felzenszwalb_k"), std::string::npos);
  o = {};
  o.felzenszwalb_sigma = -1;
  EXPECT_NE(ErrorOf(o).find("felzenszwalb_sigma"), std::string::npos);
  o = {};
  o.felzenszwalb_min_size = 0;
  EXPECT_NE(ErrorOf(o).find("felzenszwalb_min_size"), std::string::npos);
  o = {};
  o.felzenszwalb_sliver_fraction = 1.5;
  EXPECT_NE(ErrorOf(o).find("felzenszwalb_sliver_fraction"), std::string::npos);
  o = {};
  o.method = SegmenterMethod::kCocoRle;
  EXPECT_NE(ErrorOf(o).find("masks_dir"), std::string::npos);
}

TEST(CreateSegmenter, DispatchesOnMethodAndSendsModelsToTheModelFactory) {
  EXPECT_EQ(CreateSegmenter({})->Name(), "felzenszwalb");
  SegmenterOptions coco;
  coco.method = SegmenterMethod::kCocoRle;
  coco.masks_dir = "/tmp";
  EXPECT_EQ(CreateSegmenter(coco)->Name(), "coco-rle");
  SegmenterOptions sam;
  sam.method = SegmenterMethod::kSam;
  sam.model_dir = "/models/sam";
  try {
    CreateSegmenter(sam);
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("CreateSegmenterAny"), std::string::npos) << e.what();
  }
}

Segment BoxSegment(int h, int w, cv::Rect r) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  m(r).setTo(255);
  return MakeSegment(EncodeMask(m));
}

TEST(DropSmallSegments, DropsByAreaFraction) {
  // 100x100 image: areas 4, 20, 25, 400 pixels; 0.2% = 20 pixels.
  std::vector<Segment> s = {BoxSegment(100, 100, {0, 0, 2, 2}),
                            BoxSegment(100, 100, {10, 10, 4, 5}),
                            BoxSegment(100, 100, {20, 20, 5, 5}),
                            BoxSegment(100, 100, {50, 50, 20, 20})};
  DropSmallSegments(s, 100, 100, 0.002);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].area, 20);  // exactly at the threshold is kept
  EXPECT_EQ(s[1].area, 25);
  EXPECT_EQ(s[2].area, 400);
  DropSmallSegments(s, 100, 100, 0.03);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].area, 400);
}

TEST(DropSmallSegments, AlwaysDropsEmptySegments) {
  std::vector<Segment> s = {MakeSegment(EncodeMask(cv::Mat(5, 5, CV_8UC1, cv::Scalar(0)))),
                            BoxSegment(5, 5, {0, 0, 1, 1})};
  DropSmallSegments(s, 5, 5, 0.0);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].area, 1);
}

TEST(SegmentsFromLabels, MatchesEncodeMaskPerLabel) {
  cv::Mat labels(7, 9, CV_32SC1);
  cv::RNG rng(3);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) labels.at<int>(y, x) = rng.uniform(-1, 4);
  labels.at<int>(0, 0) = 5;  // label 4 never occurs
  const std::vector<Segment> s = SegmentsFromLabels(labels);
  ASSERT_EQ(s.size(), 5u);  // labels 0, 1, 2, 3, 5
  const int expected_label[] = {0, 1, 2, 3, 5};
  for (int i = 0; i < 5; ++i) {
    cv::Mat m = labels == expected_label[i];
    EXPECT_EQ(s[i].mask, EncodeMask(m)) << "label " << expected_label[i];
    EXPECT_EQ(s[i].area, cv::countNonZero(m));
  }
  const cv::Mat back = LabelsFromSegments(s, 7, 9);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(cv::countNonZero((back == i) != (labels == expected_label[i])), 0);
  EXPECT_EQ(cv::countNonZero((back == -1) != (labels == -1)), 0);
}

}  // namespace
}  // namespace robohop
