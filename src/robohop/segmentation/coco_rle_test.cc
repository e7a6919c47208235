#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robohop/core/error.h"
#include "robohop/segmentation/segmenter.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {
using nlohmann::json;

cv::Mat RandomBlobMask(int h, int w, int seed) {
  cv::RNG rng(seed);
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  const int x = rng.uniform(0, w / 2), y = rng.uniform(0, h / 2);
  m(cv::Rect(x, y, rng.uniform(2, w / 2), rng.uniform(2, h / 2))).setTo(255);
  m.at<std::uint8_t>(h - 1, w - 1) = 255;  // a run that ends the mask
  return m;
}

json Record(const cv::Mat& m, bool compressed, double iou = 0.9, double stab = 0.95) {
  const RleMask rle = EncodeMask(m);
  json counts;
  if (compressed) counts = CompressCounts(rle.counts);
  else counts = rle.counts;
  return {{"segmentation", {{"size", {m.rows, m.cols}}, {"counts", counts}}},
          {"area", cv::countNonZero(m)},
          {"predicted_iou", iou},
          {"stability_score", stab}};
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string ErrorReading(const std::string& path, int h = 20, int w = 30) {
  try {
    ReadCocoRleMasks(path, h, w);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected robohop::Error for " << path;
  return "";
}

TEST(CocoRle, RoundTripsCompressedAndListCounts) {
  testing::TempDir dir;
  std::vector<cv::Mat> masks;
  json doc = json::array();
  for (int i = 0; i < 6; ++i) {
    masks.push_back(RandomBlobMask(20, 30, i));
    doc.push_back(Record(masks.back(), /*compressed=*/i % 2 == 0, 0.5 + 0.05 * i, 0.9));
  }
  Write(dir.File("a.json"), doc.dump());
  const std::vector<Segment> s = ReadCocoRleMasks(dir.File("a.json"), 20, 30);
  ASSERT_EQ(s.size(), masks.size());
  for (std::size_t i = 0; i < masks.size(); ++i) {
    EXPECT_EQ(s[i].mask, EncodeMask(masks[i])) << i;
    EXPECT_EQ(cv::countNonZero(DecodeMask(s[i].mask) != masks[i]), 0) << i;
    EXPECT_EQ(s[i].area, cv::countNonZero(masks[i]));
    EXPECT_FLOAT_EQ(s[i].predicted_iou, 0.5f + 0.05f * i);
    EXPECT_FLOAT_EQ(s[i].stability_score, 0.9f);
  }
}

TEST(CocoRle, AcceptsAnnotationsObjectAndMissingScores) {
  testing::TempDir dir;
  const cv::Mat m = RandomBlobMask(20, 30, 9);
  json rec = Record(m, true);
  rec.erase("predicted_iou");
  rec.erase("stability_score");
  Write(dir.File("b.json"), json{{"annotations", {rec}}}.dump());
  const std::vector<Segment> s = ReadCocoRleMasks(dir.File("b.json"), 20, 30);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].mask, EncodeMask(m));
  EXPECT_EQ(s[0].predicted_iou, 0.f);
}

TEST(CocoRle, ResizesMasksOfAnotherSizeNearest) {
  testing::TempDir dir;
  cv::Mat big(40, 60, CV_8UC1, cv::Scalar(0));
  big(cv::Rect(10, 8, 20, 16)).setTo(255);  // -> rows 4..11, cols 5..14 at half size
  Write(dir.File("c.json"), json::array({Record(big, true)}).dump());
  const std::vector<Segment> s = ReadCocoRleMasks(dir.File("c.json"), 20, 30);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].mask.height, 20);
  EXPECT_EQ(s[0].mask.width, 30);
  cv::Mat expected(20, 30, CV_8UC1, cv::Scalar(0));
  expected(cv::Rect(5, 4, 10, 8)).setTo(255);
  EXPECT_EQ(s[0].mask, EncodeMask(expected));
}

TEST(CocoRle, SegmenterFindsFileByStemAndDropsSmall) {
  testing::TempDir dir;
  cv::Mat small(20, 30, CV_8UC1, cv::Scalar(0)), large = small.clone();
  small.at<std::uint8_t>(3, 3) = 255;                  // 1 px < 0.2% of 600? no: 1.2 px
  large(cv::Rect(0, 0, 10, 10)).setTo(255);
  Write(dir.File("Image042.json"), json::array({Record(small, true), Record(large, false)}).dump());
  SegmenterOptions o;
  o.method = SegmenterMethod::kCocoRle;
  o.masks_dir = dir.path().string();
  const auto seg = CreateSegmenter(o);
  const cv::Mat image(20, 30, CV_8UC3, cv::Scalar(1, 2, 3));
  const std::vector<Segment> s = seg->Segment(image, "/data/day_left/Image042.jpg");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].area, 100);
  try {
    seg->Segment(image, "/data/day_left/Image043.jpg");
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Image043.json"), std::string::npos) << e.what();
  }
}

TEST(CocoRle, MalformedFilesGiveErrorsNamingTheFile) {
  testing::TempDir dir;
  const cv::Mat m = RandomBlobMask(20, 30, 1);
  struct Case {
    std::string name, text, expect;
  };
  json bad_sum = Record(m, false);
  bad_sum["segmentation"]["counts"].push_back(5);
  json bad_string = Record(m, true);
  bad_string["segmentation"]["counts"] = "1 2 3";  // space < '0': invalid character
  json no_size = Record(m, true);
  no_size["segmentation"].erase("size");
  json neg_count = Record(m, false);
  neg_count["segmentation"]["counts"][0] = -3;
  json counts_obj = Record(m, true);
  counts_obj["segmentation"]["counts"] = json::object();
  json bad_iou = Record(m, true);
  bad_iou["predicted_iou"] = "high";
  const std::vector<Case> cases = {
      {"invalid.json", "[{\"segmentation\": ", "not valid JSON"},
      {"number.json", "42", "array"},
      {"object.json", "{\"masks\": []}", "annotations"},
      {"strings.json", "[\"a\", \"b\"]", "record 0"},
      {"noseg.json", "[{\"area\": 3}]", "segmentation"},
      {"nosize.json", json::array({no_size}).dump(), "size"},
      {"badsum.json", json::array({Record(m, true), bad_sum}).dump(), "record 1"},
      {"badstring.json", json::array({bad_string}).dump(), "counts"},
      {"negcount.json", json::array({neg_count}).dump(), "counts"},
      {"countsobj.json", json::array({counts_obj}).dump(), "counts"},
      {"badiou.json", json::array({bad_iou}).dump(), "predicted_iou"},
  };
  for (const Case& c : cases) {
    Write(dir.File(c.name), c.text);
    const std::string msg = ErrorReading(dir.File(c.name));
    EXPECT_NE(msg.find(c.name), std::string::npos) << c.name << ": " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
  }
  const std::string missing = ErrorReading(dir.File("missing.json"));
  EXPECT_NE(missing.find("missing.json"), std::string::npos);
  EXPECT_NE(missing.find("does not exist"), std::string::npos);
}

// Reads `path` with the address space capped at 1 GB more than the process
// uses, and exits 0 when it is refused with "exceeds the limit" (a decode of
// a mask of several GB would die of bad_alloc first).
[[noreturn]] void ReadUnderAMemoryCapAndExit(const std::string& path) {
  long pages = 0;
  std::ifstream("/proc/self/statm") >> pages;
  const rlim_t cap = static_cast<rlim_t>(pages) * static_cast<rlim_t>(sysconf(_SC_PAGESIZE)) + (rlim_t{1} << 30);
  const rlimit limit{cap, cap};
  if (setrlimit(RLIMIT_AS, &limit) != 0) std::_Exit(2);
  try {
    ReadCocoRleMasks(path, 20, 30);
  } catch (const Error& e) {
    std::_Exit(std::string(e.what()).find("exceeds the limit") != std::string::npos ? 0 : 3);
  }
  std::_Exit(4);
}

// Issue 13, case 4: a 65536 x 65536 mask whose three counts sum to its 2^32
// pixels took 4.4 GB and 21 s; it is refused before decoding, naming the file.
TEST(CocoRle, HugeMaskIsRefusedBeforeDecoding) {
  testing::TempDir dir;
  const std::string path = dir.File("bomb.json");
  Write(path, R"([{"segmentation": {"size": [65536, 65536], "counts": [4294967295, 0, 1]}}])");
  const std::string msg = ErrorReading(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("exceeds the limit"), std::string::npos) << msg;
  // Before decoding: with the address space capped at 1 GB more than it
  // uses, a process that decoded the mask (4 GB) would die of bad_alloc.
  EXPECT_EXIT(ReadUnderAMemoryCapAndExit(path), ::testing::ExitedWithCode(0), "");
}

// Issue 13, case 5: masks of another aspect ratio were stretched silently.
TEST(CocoRle, MasksOfAnotherAspectRatioAreRefused) {
  testing::TempDir dir;
  const std::string path = dir.File("square.json");
  Write(path, json::array({Record(RandomBlobMask(40, 40, 2), true)}).dump());
  const std::string msg = ErrorReading(path, 20, 30);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("another aspect ratio"), std::string::npos) << msg;
  // One pixel of rounding is fine: 41 x 60 scales to 20 x 30 (20.5 rounded).
  Write(path, json::array({Record(RandomBlobMask(41, 60, 3), true)}).dump());
  EXPECT_EQ(ReadCocoRleMasks(path, 20, 30).size(), 1u);
}

TEST(CocoRle, FilesBeyondTheByteLimitAreRefused) {
  testing::TempDir dir;
  const std::string path = dir.File("m.json");
  Write(path, json::array({Record(RandomBlobMask(20, 30, 4), true)}).dump());
  InputLimits limits;
  limits.max_json_bytes = 10;
  try {
    ReadCocoRleMasks(path, 20, 30, limits);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("InputLimits.max_json_bytes"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace robohop
