#include "robohop/core/rle.h"

#include <random>

#include <gtest/gtest.h>

#include "robohop/core/error.h"

namespace robohop {
namespace {

TEST(Rle, EncodesColumnMajorStartingWithZeros) {
  // 3x2 mask, column-major pixels: (0,0)=1 (1,0)=1 (2,0)=0 | (0,1)=0 (1,1)=1 (2,1)=1
  cv::Mat m = (cv::Mat_<std::uint8_t>(3, 2) << 1, 0, 1, 1, 0, 1);
  const RleMask rle = EncodeMask(m);
  EXPECT_EQ(rle.height, 3);
  EXPECT_EQ(rle.width, 2);
  EXPECT_EQ(rle.counts, (std::vector<std::uint32_t>{0, 2, 2, 2}));
  EXPECT_EQ(MaskArea(rle), 4);
}

TEST(Rle, RandomMasksRoundTrip) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const int h = 1 + rng() % 40, w = 1 + rng() % 40;
    cv::Mat m(h, w, CV_8UC1);
    const int density = rng() % 100;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) m.at<std::uint8_t>(y, x) = (int(rng() % 100) < density) ? 255 : 0;
    const RleMask rle = EncodeMask(m);
    EXPECT_NO_THROW(ValidateRle(rle, "t"));
    cv::Mat back = DecodeMask(rle);
    EXPECT_EQ(cv::countNonZero(back != m), 0) << "trial " << trial;
    EXPECT_EQ(MaskArea(rle), cv::countNonZero(m));
    EXPECT_EQ(DecompressCounts(CompressCounts(rle.counts)), rle.counts);
  }
}

TEST(Rle, MatchesPycocotoolsString) {
  // pycocotools: encode of a 4x4 mask with a 2x2 square at rows 1-2, cols 1-2
  // gives counts [5, 2, 2, 2, 5] and the string "52203".
  cv::Mat m = cv::Mat::zeros(4, 4, CV_8UC1);
  m(cv::Rect(1, 1, 2, 2)).setTo(1);
  const RleMask rle = EncodeMask(m);
  EXPECT_EQ(rle.counts, (std::vector<std::uint32_t>{5, 2, 2, 2, 5}));
  EXPECT_EQ(CompressCounts(rle.counts), "52203");
  EXPECT_EQ(DecompressCounts("52203"), rle.counts);
}

TEST(Rle, LargeCountsUseContinuationCharacters) {
  const std::vector<std::uint32_t> counts{100000, 3, 7, 250000, 1};
  EXPECT_EQ(DecompressCounts(CompressCounts(counts)), counts);
}

TEST(Rle, MalformedStringThrows) {
  EXPECT_THROW(DecompressCounts("\x01"), Error);
  EXPECT_THROW(DecompressCounts("o"), Error);  // 'o' - 48 = 63: continuation with nothing after
}

TEST(Rle, ValidateRejectsWrongSum) {
  RleMask rle{2, 2, {1, 2}};
  EXPECT_THROW(ValidateRle(rle, "mask.json"), Error);
  try {
    ValidateRle(rle, "mask.json");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mask.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace robohop
