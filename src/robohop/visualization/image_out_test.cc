#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/core/bag.h"
#include "robohop/core/error.h"
#include "robohop/testing/testing.h"
#include "robohop/visualization/draw.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

TopologicalMap OneFrameMap(const std::string& source, cv::Size size) {
  TopologicalMap map;
  testing::AddFrame(map, size);
  map.frames[0].source_path = source;
  testing::FinishMap(map);
  return map;
}

bool AllEqual(const cv::Mat& image, cv::Vec3b value) {
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      if (image.at<cv::Vec3b>(y, x) != value) return false;
  return true;
}

TEST(LoadFrameImage, GrayForGeneratedOrMissingSources) {
  for (const std::string& path : {std::string(), std::string("/nonexistent/robohop/img.png")}) {
    const cv::Mat im = LoadFrameImage(OneFrameMap(path, {40, 30}), FrameId(0));
    ASSERT_EQ(im.type(), CV_8UC3);
    ASSERT_EQ(im.size(), cv::Size(40, 30));
    EXPECT_TRUE(AllEqual(im, {128, 128, 128})) << path;
  }
}

// Issue 24 item 5: a frame whose image cannot be had is gray without a word;
// now `gap` says why, and a frame large enough says it in the image too.
TEST(LoadFrameImage, SaysWhyAnImageIsMissing) {
  std::string gap;
  const std::string missing = "/nonexistent/robohop/img.png";
  const cv::Mat im = LoadFrameImage(OneFrameMap(missing, {320, 240}), FrameId(0), &gap);
  ASSERT_EQ(im.size(), cv::Size(320, 240));
  EXPECT_NE(gap.find(missing), std::string::npos) << gap;
  EXPECT_NE(gap.find("does not exist"), std::string::npos) << gap;
  EXPECT_FALSE(AllEqual(im, {128, 128, 128}));  // the reason is written on it
  EXPECT_EQ(im.at<cv::Vec3b>(230, 300), cv::Vec3b(128, 128, 128));
  // A frame of `map --bag` is read back from its bag; a missing bag is named.
  const std::string bag = "/nonexistent/robohop/drive.bag:/camera/image#3@12.500000";
  LoadFrameImage(OneFrameMap(bag, {320, 240}), FrameId(0), &gap);
  EXPECT_NE(gap.find("--bag /nonexistent/robohop/drive.bag: no such file"), std::string::npos) << gap;
  LoadFrameImage(OneFrameMap("", {320, 240}), FrameId(0), &gap);
  EXPECT_NE(gap.find("no source image"), std::string::npos) << gap;
  testing::TempDir dir;
  const std::string red = dir.File("red.png");
  WriteImage(red, cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 255)));
  LoadFrameImage(OneFrameMap(red, {32, 24}), FrameId(0), &gap);
  EXPECT_EQ(gap, "");
}

TEST(BagSource, FormatsAndParsesFromTheRight) {
  const BagSource s{"/data/a:b#c@d.bag", "/camera/image", 12, 3.5};
  const std::string text = FormatBagSource(s);
  EXPECT_EQ(text, "/data/a:b#c@d.bag:/camera/image#12@3.500000");
  BagSource back;
  ASSERT_TRUE(ParseBagSource(text, &back));
  EXPECT_EQ(back.bag, s.bag);
  EXPECT_EQ(back.topic, s.topic);
  EXPECT_EQ(back.index, 12u);
  EXPECT_DOUBLE_EQ(back.stamp_s, 3.5);
  for (const char* not_bag : {"/images/f1.png", "a@b.png", "x:/t#@1", "x:/t#1@", "x:t#1@2", "x:/t#1a@2"})
    EXPECT_FALSE(ParseBagSource(not_bag, &back)) << not_bag;
}

TEST(LoadFrameImage, ReadsAndResizesToTheFrameSize) {
  testing::TempDir dir;
  const std::string path = dir.File("red.png");
  WriteImage(path, cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 255)));
  const cv::Mat im = LoadFrameImage(OneFrameMap(path, {32, 24}), FrameId(0));
  ASSERT_EQ(im.size(), cv::Size(32, 24));
  EXPECT_TRUE(AllEqual(im, {0, 0, 255}));
  // A file that is not an image also falls back to gray.
  const std::string junk = dir.File("junk.png");
  { std::ofstream(junk) << "not a png"; }
  EXPECT_TRUE(AllEqual(LoadFrameImage(OneFrameMap(junk, {8, 6}), FrameId(0)), {128, 128, 128}));
}

TEST(LoadFrameImage, ThrowsOnFrameOutsideTheMap) {
  EXPECT_THROW(LoadFrameImage(OneFrameMap("", {8, 6}), FrameId(1)), Error);
  EXPECT_THROW(LoadFrameImage(OneFrameMap("", {0, 0}), FrameId(0)), Error);
}

TEST(WritePng, RoundTripsPixels) {
  testing::TempDir dir;
  cv::Mat image(17, 23, CV_8UC3);
  cv::randu(image, 0, 256);
  // PNG (lossless) by default; a .jpg name gets a JPEG.
  for (const std::string name : {"figure.png", "figure.jpg", "figure"}) {
    WriteImage(dir.File(name), image);
    const cv::Mat back = cv::imread(dir.File(name), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.size(), image.size());
    std::ifstream in(dir.File(name), std::ios::binary);
    char sig[4] = {};
    in.read(sig, 4);
    if (name == "figure.jpg") {
      EXPECT_EQ(static_cast<unsigned char>(sig[0]), 0xFF);
      EXPECT_EQ(static_cast<unsigned char>(sig[1]), 0xD8);
    } else {
      EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0) << name;
      EXPECT_EQ(std::string(sig + 1, 3), "PNG") << name;
    }
  }
}

TEST(WritePng, ErrorNamesTheFile) {
  testing::TempDir dir;
  const std::string missing = dir.File("no_such_dir/figure.png");
  try {
    WriteImage(missing, cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(0)));
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(missing));
  EXPECT_THROW(WriteImage(dir.File("empty.png"), cv::Mat()), Error);
  EXPECT_THROW(WriteImage(dir.path().string(), cv::Mat(4, 4, CV_8UC3)), Error);  // a directory
}

}  // namespace
}  // namespace robohop
