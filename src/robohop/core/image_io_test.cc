#include "robohop/core/image_io.h"

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <zlib.h>

#include "robohop/core/error.h"
#include "robohop/core/video.h"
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

TEST(ImageIo, DecodesBytesInMemoryAndNamesTheSourceOnGarbage) {
  cv::Mat img(5, 7, CV_8UC3);
  cv::randu(img, 0, 255);
  const cv::Mat png = DecodeImage(EncodePng(img), "topic /camera");
  EXPECT_EQ(cv::norm(png, img, cv::NORM_INF), 0);
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", img, jpeg);
  const cv::Mat back = DecodeImage(jpeg, "topic /camera");
  EXPECT_EQ(back.size(), img.size());
  EXPECT_EQ(back.type(), CV_8UC3);
  std::vector<std::uint8_t> bad = EncodePng(img);
  bad.resize(bad.size() / 2);
  try {
    DecodeImage(bad, "topic /camera");
    FAIL() << "a truncated PNG decoded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("topic /camera"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DecodeImage({}, "topic /camera"), Error);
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

// A random-ish picture with smooth and sharp parts (JPEG blocks, filters).
cv::Mat Picture(int w, int h, int type = CV_8UC3) {
  cv::Mat m(h, w, type);
  std::mt19937 rng(7);
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(type == CV_16UC1 ? 65535 : 255));
  cv::GaussianBlur(m, m, {5, 5}, 0);
  cv::rectangle(m, {w / 4, h / 4}, {w / 2, h / 2}, cv::Scalar(255, 0, 40), cv::FILLED);
  return m;
}

void ExpectSame(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_EQ(a.type(), b.type()) << what;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0) << what;
}

using ::robohop::testing::ErrorOf;  // testing/testing.h

// Our decoders give what cv::imread gives, byte for byte, for every format
// and layout robohop reads (BMP and PPM through the OpenCV I/O plugin).
TEST(ImageIo, DecodesAsImreadDoes) {
  testing::TempDir dir;
  const cv::Mat bgr = Picture(67, 45);
  cv::Mat grey, bgra, grey16;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgra.col(3).setTo(cv::Scalar::all(90));
  grey.convertTo(grey16, CV_16U, 257);
  int i = 0;
  for (const cv::Mat& m : {bgr, grey, bgra, grey16})
    for (const std::string ext : {".png", ".jpg", ".webp", ".tif", ".bmp", ".ppm", ".pgm"}) {
      if (m.depth() == CV_16U && ext != ".png" && ext != ".tif" && ext != ".pgm") continue;
      if (m.channels() == 4 && (ext == ".jpg" || ext == ".ppm" || ext == ".pgm")) continue;
      if ((ext == ".ppm" && m.channels() != 3) || (ext == ".pgm" && m.channels() != 1)) continue;
      const std::string path = dir.File("p" + std::to_string(i++) + ext);
      ASSERT_TRUE(cv::imwrite(path, m)) << path;
      ExpectSame(ReadImage(path), cv::imread(path, cv::IMREAD_COLOR), path);
      if (ext == ".png") ExpectSame(ReadImageUnchanged(path), cv::imread(path, cv::IMREAD_UNCHANGED), path);
    }
}

TEST(ImageIo, DecodesRealJpegsAsImreadDoes) {
  ROBOHOP_REQUIRE_SHARED(shared);
  for (const char* name : {"Image000.jpg", "Image123.jpg"}) {
    const std::string path = shared + "/data/gardens_point/day_left/" + name;
    ExpectSame(ReadImage(path), cv::imread(path, cv::IMREAD_COLOR), path);
  }
  const std::string pano = shared + "/data/panorama/panocontext_bedroom.png";
  ExpectSame(ReadImage(pano), cv::imread(pano, cv::IMREAD_COLOR), pano);
}

TEST(ImageIo, WritesPngAndJpegThatReadBack) {
  testing::TempDir dir;
  const cv::Mat bgr = Picture(40, 30);
  WriteImage(dir.File("a.png"), bgr);
  ExpectSame(cv::imread(dir.File("a.png"), cv::IMREAD_UNCHANGED), bgr, "png");
  const cv::Mat ids = Picture(40, 30, CV_16UC1);
  WriteImage(dir.File("ids.png"), ids);
  ExpectSame(ReadImageUnchanged(dir.File("ids.png")), ids, "16-bit png");
  ExpectSame(cv::imread(dir.File("ids.png"), cv::IMREAD_UNCHANGED), ids, "16-bit png by imread");
  cv::Mat bgra;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  WriteImage(dir.File("a4.png"), bgra);
  ExpectSame(ReadImageUnchanged(dir.File("a4.png")), bgra, "bgra png");
  WriteImage(dir.File("a.jpg"), bgr);
  const cv::Mat jpg = ReadImage(dir.File("a.jpg"));
  ASSERT_EQ(jpg.size(), bgr.size());
  // Quality 95: as close to the original as OpenCV's own quality-95 JPEG.
  ASSERT_TRUE(cv::imwrite(dir.File("cv.jpg"), bgr, {cv::IMWRITE_JPEG_QUALITY, 95}));
  const double ours = cv::norm(jpg, bgr, cv::NORM_L1), theirs = cv::norm(cv::imread(dir.File("cv.jpg")), bgr, cv::NORM_L1);
  EXPECT_LE(ours, 1.05 * theirs + bgr.total()) << ours << " vs " << theirs;
  std::filesystem::remove(dir.File("cv.jpg"));
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 4u) << "a temporary file was left behind";
}

TEST(ImageIo, WriteFailuresNameTheFileAndLeaveNothing) {
  testing::TempDir dir;
  const std::string missing = dir.File("no/such/dir/x.png");
  EXPECT_NE(ErrorOf([&] { WriteImage(missing, Picture(4, 4), "--record"); }).find(missing), std::string::npos);
  EXPECT_NE(ErrorOf([&] { WriteImage(dir.File("e.png"), cv::Mat()); }).find("empty"), std::string::npos);
  EXPECT_THROW(WriteImage(dir.File("f.png"), cv::Mat(4, 4, CV_32FC1, cv::Scalar(0))), Error);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  // An existing file is replaced whole.
  WriteImage(dir.File("r.png"), Picture(8, 8));
  WriteImage(dir.File("r.png"), Picture(16, 12));
  EXPECT_EQ(ReadImage(dir.File("r.png")).size(), cv::Size(16, 12));
}

TEST(ImageIo, TruncatedAndCorruptFilesAreErrorsNamingThem) {
  testing::TempDir dir;
  ASSERT_TRUE(cv::imwrite(dir.File("full.jpg"), Picture(64, 48)));
  ASSERT_TRUE(cv::imwrite(dir.File("full.png"), Picture(64, 48)));
  for (const char* name : {"full.jpg", "full.png"}) {
    std::ifstream in(dir.File(name), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string cut = dir.File(std::string("cut_") + name);
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    const std::string m = ErrorOf([&] { ReadImage(cut); });
    EXPECT_NE(m.find(cut), std::string::npos) << m;
    EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  }
  std::ofstream(dir.File("empty.png")) << "";
  EXPECT_NE(ErrorOf([&] { ReadImage(dir.File("empty.png")); }).find("empty"), std::string::npos);
}

// A PNG header claiming 100000 x 100000 pixels is refused before anything
// of that size is allocated (the file itself is 87 bytes).
TEST(ImageIo, HugeDeclaredSizeIsRefusedBeforeAllocating) {
  testing::TempDir dir;
  auto be32 = [](std::string& s, std::uint32_t v) {
    for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
  };
  auto chunk = [&](std::string& out, const std::string& type, const std::string& data) {
    be32(out, static_cast<std::uint32_t>(data.size()));
    const std::string td = type + data;
    out += td;
    be32(out, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(td.data()), td.size())));
  };
  std::string ihdr;
  be32(ihdr, 100000);
  be32(ihdr, 100000);
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB
  std::string png = "\x89PNG\r\n\x1a\n";
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8));
  chunk(png, "IEND", "");
  std::ofstream(dir.File("bomb.png"), std::ios::binary) << png;
  const std::string m = ErrorOf([&] { ReadImage(dir.File("bomb.png")); });
  EXPECT_NE(m.find("larger than robohop reads"), std::string::npos) << m;
  EXPECT_NE(m.find("bomb.png"), std::string::npos) << m;
}

TEST(ImageIo, DecodesImagesInMemoryWithAPixelBound) {
  cv::Mat img(30, 40, CV_8UC3);
  cv::randu(img, 0, 255);
  std::vector<std::uint8_t> png = EncodePng(img), jpg;
  cv::imencode(".jpg", img, jpg);
  EXPECT_EQ(cv::norm(DecodeImage(png, "upload"), img, cv::NORM_INF), 0);
  EXPECT_EQ(DecodeImage(jpg, "upload").size(), img.size());
  auto message = [](const std::vector<std::uint8_t>& bytes, std::uint64_t max_pixels) {
    try {
      DecodeImage(bytes, "upload", max_pixels);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(png, 1199).find("larger than"), std::string::npos);
  EXPECT_NE(message(jpg, 1199).find("larger than"), std::string::npos);
  EXPECT_EQ(message(png, 1200), "");
  EXPECT_NE(message({'B', 'M', 0, 0}, 1200).find("not a JPEG, PNG or WebP"), std::string::npos);
  EXPECT_NE(message({}, 1200).find("upload: empty"), std::string::npos);
  png.resize(png.size() / 2);
  EXPECT_NE(message(png, 1200).find("upload"), std::string::npos);
}

TEST(Video, NotAVideoIsAnErrorNamingTheFile) {
  testing::TempDir dir;
  std::ofstream(dir.File("v.mp4")) << "not a video at all";
  const std::string m = ErrorOf([&] { OpenVideoFile(dir.File("v.mp4"), "--video"); });
  EXPECT_NE(m.find("--video"), std::string::npos) << m;
  EXPECT_NE(m.find("v.mp4"), std::string::npos) << m;
  EXPECT_NE(ErrorOf([&] { OpenVideoFile(dir.File("none.mp4")); }).find("no such file"), std::string::npos);
}

// Issue 24 item 15: a directory or a device given as --video (or --bag) was
// "no such file"; the message says what it is.
TEST(Video, ADirectoryOrDeviceIsCalledWhatItIs) {
  testing::TempDir dir;
  const std::string folder = dir.File("clips");
  std::filesystem::create_directory(folder);
  std::string m = ErrorOf([&] { OpenVideoFile(folder, "--video"); });
  EXPECT_NE(m.find("--video " + folder + ": is a directory, not a file"), std::string::npos) << m;
  m = ErrorOf([&] { OpenVideoFile("/dev/null", "--video"); });
  EXPECT_NE(m.find("--video /dev/null: is a character device, not a file"), std::string::npos) << m;
  m = ErrorOf([&] { RequireRegularFile(folder, "--bag " + folder); });
  EXPECT_NE(m.find("--bag " + folder + ": is a directory, not a file"), std::string::npos) << m;
  EXPECT_NO_THROW(RequireRegularFile("/proc/self/status", "x"));
}

}  // namespace
}  // namespace robohop
