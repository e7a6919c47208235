#include "robohop/core/image_io.h"

#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/core/error.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

TEST(ImageIo, ListsDirectorySortedAndReads) {
  testing::TempDir dir;
  cv::Mat img(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::imwrite(dir.File("b.png"), img);
  cv::imwrite(dir.File("a.png"), img);
  std::ofstream(dir.File("notes.txt")) << "x";
  const auto files = ListImages({dir.path().string()});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_NE(files[0].find("a.png"), std::string::npos);
  const cv::Mat back = ReadImage(files[1]);
  EXPECT_EQ(back.size(), img.size());
}

TEST(ImageIo, EmptyDirectoryIsAnErrorNamingIt) {
  testing::TempDir dir;
  try {
    ListImages({dir.path().string()});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.path().string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no image"), std::string::npos);
  }
}

TEST(ImageIo, NonImageFileIsAnError) {
  testing::TempDir dir;
  std::ofstream(dir.File("fake.jpg")) << "not a jpeg";
  EXPECT_THROW(ReadImage(dir.File("fake.jpg")), Error);
  EXPECT_THROW(ReadImage(dir.File("missing.jpg")), Error);
  EXPECT_THROW(ListImages({dir.File("missing.jpg")}), Error);
}

}  // namespace
}  // namespace robohop
