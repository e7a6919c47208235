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

// Issue 13, case 4: sizes beyond the limits are refused before decoding,
// and sums are overflow-checked.
TEST(Rle, ValidateRefusesMasksBeyondTheLimits) {
  const RleMask huge{65536, 65536, {4294967295u, 0u, 1u}};  // sums to 2^32 = 65536^2
  try {
    ValidateRle(huge, "huge");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("InputLimits.max_mask_side"), std::string::npos) << e.what();
  }
  InputLimits raised;
  raised.max_mask_side = 65536;
  raised.max_mask_pixels = std::int64_t{1} << 32;
  ASSERT_TRUE(raised.IsValid(nullptr));
  EXPECT_NO_THROW(ValidateRle(huge, "huge", raised));
  InputLimits side_only = raised;
  side_only.max_mask_pixels = 1000;
  EXPECT_THROW(ValidateRle(RleMask{100, 100, {10000}}, "m", side_only), Error);
  std::string error;
  side_only.max_mask_side = 0;
  EXPECT_FALSE(side_only.IsValid(&error));
  EXPECT_NE(error.find("max_mask_side"), std::string::npos) << error;
}

TEST(Rle, ValidateSumOfManyHugeRunsDoesNotWrapAround) {
  // 2^32 runs of 2^32 - 1 would wrap a 64-bit sum; it stops at the first excess.
  RleMask m{2, 2, std::vector<std::uint32_t>(1000, 0xffffffffu)};
  try {
    ValidateRle(m, "m");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sum to more than"), std::string::npos) << e.what();
  }
}

TEST(Rle, DecompressRefusesOutOfRangeValues) {
  // 12 characters of 5 bits each: a 60-bit value, far beyond uint32.
  EXPECT_THROW(DecompressCounts(std::string(11, 'o') + "?"), Error);
  EXPECT_THROW(DecompressCounts("00" + std::string(11, 'o') + "?"), Error);
  EXPECT_THROW(DecodeMask(RleMask{-1, 3, {}}), Error);
}

}  // namespace
}  // namespace robohop
