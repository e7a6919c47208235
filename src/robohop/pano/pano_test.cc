#include "robohop/pano/pano.h"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core/mat.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

// Signed difference of two longitudes in (-180, 180].
double LonDiff(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180) d -= 360;
  if (d <= -180) d += 360;
  return d;
}

// A panorama whose colour varies smoothly and periodically with longitude
// and latitude (no seam of its own).
cv::Mat SmoothPano(int w, int h) {
  cv::Mat pano(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double lon = 2 * std::numbers::pi * (x + 0.5) / w, lat = std::numbers::pi * (y + 0.5) / h;
      pano.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(127.5 + 120 * std::cos(lon)),
                                           cv::saturate_cast<uchar>(127.5 + 120 * std::sin(lon)),
                                           cv::saturate_cast<uchar>(255 * lat / std::numbers::pi));
    }
  return pano;
}

TEST(PanoGeometry, CentrePixelOfFrameISeesItsYaw) {
  PanoSplitOptions o;
  o.frames = 8;
  const auto views = PanoViews(o);
  ASSERT_EQ(views.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(views[i].yaw_deg, 45.0 * i);
    const LonLat c = ViewPixelToLonLat(views[i], {o.width / 2.0, o.height / 2.0});
    EXPECT_NEAR(LonDiff(c.lon_deg, 45.0 * i), 0, 1e-9) << i;
    EXPECT_NEAR(c.lat_deg, 0, 1e-9);
    // The middle of the right edge is half the field of view to the right.
    const LonLat r = ViewPixelToLonLat(views[i], {double(o.width), o.height / 2.0});
    EXPECT_NEAR(LonDiff(r.lon_deg, 45.0 * i + o.fov_deg / 2), 0, 1e-9) << i;
    // Up in the image is up in the world.
    EXPECT_GT(ViewPixelToLonLat(views[i], {o.width / 2.0, 0}).lat_deg, 30);
  }
}

TEST(PanoGeometry, RoundTripsViewAndPanoPixels) {
  PanoView v;
  v.yaw_deg = 350;
  v.pitch_deg = 12;
  v.fov_deg = 100;
  v.width = 400;
  v.height = 300;
  for (double x : {0.0, 13.5, 200.0, 399.0})
    for (double y : {0.0, 150.0, 299.5}) {
      const auto back = LonLatToViewPixel(v, ViewPixelToLonLat(v, {x, y}));
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->x, x, 1e-7);
      EXPECT_NEAR(back->y, y, 1e-7);
    }
  const cv::Size pano(1024, 512);
  const cv::Point2d p(1000.25, 37.5);
  const cv::Point2d q = LonLatToPanoPixel(PanoPixelToLonLat(p, pano), pano);
  EXPECT_NEAR(q.x, p.x, 1e-9);
  EXPECT_NEAR(q.y, p.y, 1e-9);
  // Behind the camera there is no pixel.
  EXPECT_FALSE(LonLatToViewPixel(v, {170, 0}).has_value());
  EXPECT_DOUBLE_EQ(WrapDegrees(-90), 270);
  EXPECT_DOUBLE_EQ(WrapDegrees(720), 0);
}

TEST(PanoRender, WrapsAroundTheSeamContinuously) {
  const cv::Mat pano = SmoothPano(512, 256);
  PanoView v;  // yaw 0: the view straddles the seam (x = 0 of the panorama)
  v.width = 160;
  v.height = 120;
  const cv::Mat at_seam = RenderPanoView(pano, v);
  ASSERT_EQ(at_seam.size(), cv::Size(160, 120));
  // No jump between neighbouring columns, in particular across the seam in
  // the middle of the view.
  double max_step = 0;
  for (int y = 0; y < at_seam.rows; ++y)
    for (int x = 1; x < at_seam.cols; ++x)
      for (int c = 0; c < 3; ++c)
        max_step = std::max(max_step, std::abs(double(at_seam.at<cv::Vec3b>(y, x)[c]) -
                                               at_seam.at<cv::Vec3b>(y, x - 1)[c]));
  EXPECT_LE(max_step, 8.0);
  // The same view of the panorama rolled by half a turn, at yaw 180, is the
  // same image: wrapping changes nothing.
  cv::Mat rolled;
  cv::hconcat(pano.colRange(256, 512), pano.colRange(0, 256), rolled);
  v.yaw_deg = 180;
  cv::Mat diff;
  cv::absdiff(RenderPanoView(rolled, v), at_seam, diff);
  double max_diff = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);
}

// The rendering before issue 24 (the whole panorama padded per view), kept
// as the oracle of RenderPanoView's output.
cv::Mat RenderPanoViewByPadding(const cv::Mat& pano, const PanoView& view) {
  constexpr int kPad = 2;
  cv::Mat wrapped, padded;
  cv::copyMakeBorder(pano, wrapped, 0, 0, kPad, kPad, cv::BORDER_WRAP);
  cv::copyMakeBorder(wrapped, padded, kPad, kPad, 0, 0, cv::BORDER_REPLICATE);
  cv::Mat map_x(view.height, view.width, CV_32F), map_y(view.height, view.width, CV_32F);
  for (int j = 0; j < view.height; ++j)
    for (int i = 0; i < view.width; ++i) {
      const cv::Point2d p = LonLatToPanoPixel(ViewPixelToLonLat(view, {i + 0.5, j + 0.5}), pano.size());
      map_x.at<float>(j, i) = static_cast<float>(p.x - 0.5 + kPad);
      map_y.at<float>(j, i) = static_cast<float>(p.y - 0.5 + kPad);
    }
  cv::Mat out;
  cv::remap(padded, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

// Issue 24 item 14: the view is read straight from the panorama; every pixel
// is as the padded rendering gave it, across the seam, at the poles, for
// any size and type.
TEST(PanoRender, SameImageAsPaddingThePanorama) {
  cv::RNG rng(7);
  struct Case {
    cv::Size pano;
    int type;
  };
  for (const Case& c : {Case{{64, 32}, CV_8UC3}, Case{{97, 41}, CV_8UC1}, Case{{50, 25}, CV_32FC1},
                        Case{{3, 2}, CV_8UC3}, Case{{1, 1}, CV_8UC1}, Case{{256, 128}, CV_16UC3}}) {
    cv::Mat pano(c.pano, c.type);
    rng.fill(pano, cv::RNG::UNIFORM, 0, 255);
    for (double yaw : {0.0, 0.3, 90.0, 179.9, 359.7})
      for (double pitch : {-80.0, 0.0, 33.0, 80.0})
        for (double fov : {20.0, 90.0, 170.0}) {
          PanoView v;
          v.yaw_deg = yaw;
          v.pitch_deg = pitch;
          v.fov_deg = fov;
          v.width = 37;
          v.height = 23;
          SCOPED_TRACE(::testing::Message() << c.pano << " type " << c.type << " yaw " << yaw
                                            << " pitch " << pitch << " fov " << fov);
          const cv::Mat got = RenderPanoView(pano, v), want = RenderPanoViewByPadding(pano, v);
          ASSERT_EQ(got.size(), want.size());
          ASSERT_EQ(got.type(), want.type());
          EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0);
        }
  }
}

// Counts the bytes of every cv::Mat allocated meanwhile.
class CountingAllocator : public cv::MatAllocator {
 public:
  CountingAllocator() : std_(cv::Mat::getDefaultAllocator()) { cv::Mat::setDefaultAllocator(this); }
  ~CountingAllocator() override { cv::Mat::setDefaultAllocator(std_); }
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                         cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    cv::UMatData* u = std_->allocate(dims, sizes, type, data, step, flags, usage);
    if (u != nullptr && data == nullptr) bytes += u->size;
    return u;
  }
  bool allocate(cv::UMatData* u, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    return std_->allocate(u, flags, usage);
  }
  void deallocate(cv::UMatData* u) const override { std_->deallocate(u); }
  mutable std::atomic<std::size_t> bytes{0};  // remap may allocate from its threads

 private:
  cv::MatAllocator* std_;
};

// Issue 24 item 14: rendering a view allocates memory for the view (its
// maps and image), not a copy of the panorama.
TEST(PanoRender, AllocatesForTheViewNotThePanorama) {
  const cv::Mat pano(2048, 4096, CV_8UC3, cv::Scalar(10, 20, 30));  // 25 MB
  PanoView v;  // across the seam
  v.width = 160;
  v.height = 120;
  std::size_t bytes = 0;
  {
    CountingAllocator counting;
    const cv::Mat view = RenderPanoView(pano, v);
    bytes = counting.bytes;
    EXPECT_EQ(view.at<cv::Vec3b>(60, 80), cv::Vec3b(10, 20, 30));
  }
  EXPECT_GT(bytes, 0u);
  EXPECT_LT(bytes, pano.total() * pano.elemSize() / 16) << bytes << " bytes allocated";
}

TEST(PanoRender, ViewPixelsComeFromTheirDirection) {
  // A panorama with one bright pixel block at lon 90, lat 0; it appears at the
  // centre of a view at yaw 90.
  cv::Mat pano(256, 512, CV_8UC1, cv::Scalar(0));
  pano(cv::Rect(126, 126, 4, 4)).setTo(255);  // lon 90 = x 128, lat 0 = y 128
  PanoView v;
  v.yaw_deg = 90;
  v.width = 101;
  v.height = 101;
  const cv::Mat view = RenderPanoView(pano, v);
  cv::Point max_at;
  cv::minMaxLoc(view, nullptr, nullptr, nullptr, &max_at);
  EXPECT_NEAR(max_at.x, 50, 2);
  EXPECT_NEAR(max_at.y, 50, 2);
  // And back: the view's centre pixel maps onto the block.
  cv::Mat mx, my;
  PanoToViewMaps(v, pano.size(), &mx, &my);
  EXPECT_NEAR(mx.at<float>(128, 128), 50, 1);
  EXPECT_NEAR(my.at<float>(128, 128), 50, 1);
  EXPECT_EQ(mx.at<float>(128, 384), -1.f);  // lon 270: behind the view
}

TEST(PanoSplitOptions, Validation) {
  PanoSplitOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.frames = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("frames"), std::string::npos);
  o.frames = 4;
  o.fov_deg = 180;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("fov_deg"), std::string::npos);
  EXPECT_THROW(PanoViews(o), Error);
}

TEST(PanoSplit, FolderHasFramesAndJson) {
  testing::TempDir tmp;
  cv::imwrite(tmp.File("pano.png"), SmoothPano(512, 256));
  PanoSplitOptions o;
  o.frames = 6;
  o.fov_deg = 80;
  o.width = 96;
  o.height = 64;
  const std::string dir = tmp.File("frames");
  const PanoSplit s = SplitPanoramaToFolder(tmp.File("pano.png"), dir, o);
  ASSERT_EQ(s.views.size(), 6u);
  const auto images = ListImages({dir});
  ASSERT_EQ(images.size(), 6u);
  EXPECT_EQ(std::filesystem::path(images[0]).filename(), "frame_000.png");
  EXPECT_EQ(std::filesystem::path(images[5]).filename(), "frame_005.png");
  EXPECT_EQ(ReadImage(images[3]).size(), cv::Size(96, 64));
  const PanoSplit back = ReadPanoSplit(dir + "/pano.json");
  EXPECT_EQ(back.panorama, tmp.File("pano.png"));
  EXPECT_EQ(back.pano_size, cv::Size(512, 256));
  ASSERT_EQ(back.views.size(), 6u);
  EXPECT_DOUBLE_EQ(back.views[2].yaw_deg, 120.0);
  EXPECT_DOUBLE_EQ(back.views[2].fov_deg, 80.0);
  EXPECT_EQ(back.files[4], "frame_004.png");
  // A second split into the same folder needs overwrite; then stale frames go.
  EXPECT_THROW(SplitPanoramaToFolder(tmp.File("pano.png"), dir, o), Error);
  o.frames = 4;
  SplitPanoramaToFolder(tmp.File("pano.png"), dir, o, true);
  EXPECT_EQ(ListImages({dir}).size(), 4u);
  // Foreign images are never mixed in.
  cv::imwrite(dir + "/other.png", SmoothPano(32, 16));
  EXPECT_THROW(SplitPanoramaToFolder(tmp.File("pano.png"), dir, o, true), Error);
}

TEST(PanoSplit, BadInputNamesTheFile) {
  testing::TempDir tmp;
  try {
    SplitPanoramaToFolder(tmp.File("missing.png"), tmp.File("out"), {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
  }
  {
    std::ofstream(tmp.File("bad.json")) << "{\"panorama\": 3}";
  }
  try {
    ReadPanoSplit(tmp.File("bad.json"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
  EXPECT_THROW(ReadPanoSplit(tmp.File("nope.json")), Error);
  EXPECT_EQ(PanoFrameName(7, 12), "frame_007.png");
  EXPECT_EQ(PanoFrameName(7, 1500), "frame_0007.png");
}

TEST(PanoSplit, RealPanoramaFramesOverlap) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const cv::Mat pano = ReadImage(shared + "/data/panorama/panocontext_bedroom.png");
  PanoSplitOptions o;
  o.frames = 12;
  const auto views = PanoViews(o);
  // Frames 30 degrees apart with a 90 degree field of view: the right part
  // of frame i is the left part of frame i + 1 (same directions), including
  // across the seam from the last frame to the first.
  for (int i : {0, 11}) {
    const cv::Mat a = RenderPanoView(pano, views[i]), b = RenderPanoView(pano, views[(i + 1) % 12]);
    const LonLat d = ViewPixelToLonLat(views[i], {250.5, 120.5});
    const auto pb = LonLatToViewPixel(views[(i + 1) % 12], d);
    ASSERT_TRUE(pb.has_value());
    const cv::Vec3b ca = a.at<cv::Vec3b>(120, 250);
    const cv::Vec3b cb = b.at<cv::Vec3b>(int(pb->y), int(pb->x));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ca[c], cb[c], 40) << "frame " << i;
  }
}

}  // namespace
}  // namespace robohop
