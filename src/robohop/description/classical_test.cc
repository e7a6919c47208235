#include "robohop/description/classical.h"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/description/describer.h"
#include "robohop/description/test_illumination.h"
#include "robohop/segmentation/segmenter.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

Segment RectSegment(int h, int w, cv::Rect r) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  m(r).setTo(255);
  return MakeSegment(EncodeMask(m));
}

// A textured test scene: smooth colour background, stripes, noise, a disc.
cv::Mat Scene(int h = 180, int w = 320) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(80 + x / 4, 120, 60 + y / 3);
  for (int x = 20; x < 120; x += 8) cv::line(img, {x, 20}, {x, 100}, {20, 20, 200}, 3);
  cv::Mat noise(60, 80, CV_8UC3);
  cv::RNG(2).fill(noise, cv::RNG::UNIFORM, 0, 256);
  noise.copyTo(img(cv::Rect(200, 100, 80, 60)));
  cv::circle(img, {250, 50}, 30, {200, 200, 40}, cv::FILLED);
  return img;
}

double Dot(const Matrix& a, int i, const Matrix& b, int j) { return a.row(i).dot(b.row(j)); }

TEST(ClassicalDescriber, RowsAreUnitNormAndDimIsStable) {
  const auto d = CreateClassicalDescriber({});
  const cv::Mat img = Scene();
  const std::vector<Segment> segs = CreateSegmenter({})->Segment(img, "scene.png");
  ASSERT_GT(segs.size(), 3u);
  const Matrix m = d->Describe(img, segs, "scene.png");
  ASSERT_EQ(m.rows(), static_cast<Eigen::Index>(segs.size()));
  EXPECT_EQ(m.cols(), d->Dim());
  EXPECT_GE(d->Dim(), 128);
  EXPECT_LE(d->Dim(), 512);
  for (Eigen::Index i = 0; i < m.rows(); ++i) EXPECT_NEAR(m.row(i).norm(), 1.f, 1e-4f) << i;
  // Another image size and segment count: same dimension.
  cv::Mat small;
  cv::resize(img, small, cv::Size(160, 90), 0, 0, cv::INTER_AREA);
  const Matrix m2 = d->Describe(small, {RectSegment(90, 160, {0, 0, 1, 1})}, "small.png");
  EXPECT_EQ(m2.cols(), d->Dim());
  EXPECT_NEAR(m2.row(0).norm(), 1.f, 1e-4f);  // a 1-pixel segment still gets a unit row
  EXPECT_EQ(d->Describe(img, {}, "none.png").rows(), 0);
}

TEST(ClassicalDescriber, IdenticalSegmentsGiveIdenticalDescriptors) {
  const auto d = CreateClassicalDescriber({});
  const cv::Mat img = Scene();
  const Segment s = RectSegment(180, 320, {30, 30, 60, 50});
  const Segment other = RectSegment(180, 320, {150, 20, 60, 50});
  const Matrix m = d->Describe(img, {s, other, s}, "a.png");
  EXPECT_EQ(m.row(0), m.row(2));
  const Matrix again = d->Describe(img.clone(), {s}, "b.png");  // fresh call, reused buffers
  EXPECT_EQ(again.row(0), m.row(0));
  EXPECT_LT(Dot(m, 0, m, 1), 0.99);
  // A fresh describer agrees too.
  EXPECT_EQ(CreateClassicalDescriber({})->Describe(img, {s}, "c.png").row(0), m.row(0));
}

TEST(ClassicalDescriber, ShiftedBrightenedCopyIsCloserThanOtherTexture) {
  const int h = 180, w = 320;
  const cv::Rect r(100, 50, 90, 70);
  cv::Mat base(h, w, CV_8UC3, cv::Scalar(90, 110, 100));
  cv::Mat texture_a(h, w, CV_8UC3), texture_b(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool stripe = ((x + y) / 5) % 2 == 0;                  // diagonal stripes
      const bool check = ((x / 9) + (y / 9)) % 2 == 0;             // checkerboard
      texture_a.at<cv::Vec3b>(y, x) = stripe ? cv::Vec3b(40, 160, 60) : cv::Vec3b(30, 90, 140);
      texture_b.at<cv::Vec3b>(y, x) = check ? cv::Vec3b(40, 160, 60) : cv::Vec3b(30, 90, 140);
    }
  cv::Mat img_a = base.clone(), img_shifted = base.clone(), img_b = base.clone();
  texture_a(r).copyTo(img_a(r));
  const cv::Rect rs = r + cv::Point(4, 3);
  texture_a(rs).copyTo(img_shifted(rs));
  img_shifted += cv::Scalar(15, 15, 15);
  texture_b(r).copyTo(img_b(r));
  const auto d = CreateClassicalDescriber({});
  const Matrix a = d->Describe(img_a, {RectSegment(h, w, r)}, "a.png");
  const Matrix s = d->Describe(img_shifted, {RectSegment(h, w, rs)}, "shifted.png");
  const Matrix b = d->Describe(img_b, {RectSegment(h, w, r)}, "b.png");
  const double to_shifted = Dot(a, 0, s, 0), to_other = Dot(a, 0, b, 0);
  EXPECT_GT(to_shifted, to_other + 0.05) << to_shifted << " vs " << to_other;
  EXPECT_GT(to_shifted, 0.9);
}

TEST(ClassicalDescriber, RejectsMaskOfWrongSizeNamingImage) {
  const auto d = CreateClassicalDescriber({});
  try {
    d->Describe(Scene(), {RectSegment(90, 160, {0, 0, 10, 10})}, "frame_12.png");
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_12.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(d->Describe(cv::Mat(), {}, "empty.png"), Error);
}

TEST(ClassicalDescriberOptions, EachBadFieldIsNamedAndNameTracksOptions) {
  std::string error;
  auto bad = [&](auto mutate, const char* field) {
    ClassicalDescriberOptions o;
    mutate(o);
    EXPECT_FALSE(o.IsValid(&error)) << field;
    EXPECT_NE(error.find(field), std::string::npos) << error;
    EXPECT_THROW(CreateClassicalDescriber(o), Error);
  };
  bad([](auto& o) { o.orientation_bins = 3; }, "orientation_bins");
  bad([](auto& o) { o.cell_size = 1; }, "cell_size");
  bad([](auto& o) { o.grid_stride = 0; }, "grid_stride");
  bad([](auto& o) { o.gradient_sigma = -1; }, "gradient_sigma");
  bad([](auto& o) { o.contrast_floor = -1; }, "contrast_floor");
  bad([](auto& o) { o.colour_l_bins = 0; }, "colour_l_bins");
  bad([](auto& o) { o.colour_ab_bins = 17; }, "colour_ab_bins");
  bad([](auto& o) { o.colour_ab_range = 0; }, "colour_ab_range");
  bad([](auto& o) { o.geometry_bins = 1; }, "geometry_bins");
  bad([](auto& o) { o.geometry_bump_sigma = 0; }, "geometry_bump_sigma");
  bad([](auto& o) { o.colour_weight = -1; }, "colour_weight");
  bad([](auto& o) { o.context_cell_size = 1; }, "context_cell_size");
  bad([](auto& o) { o.context_weight = -0.5f; }, "context_weight");
  bad([](auto& o) { o.texture_weight = o.context_weight = o.colour_weight = o.geometry_weight = 0; },
      "not all be zero");
  {
    ClassicalDescriberOptions o;  // context off: its weight does not count
    o.context_cell_size = 0;
    o.texture_weight = o.colour_weight = o.geometry_weight = 0;
    EXPECT_FALSE(o.IsValid(&error));
    o.geometry_weight = 1;
    EXPECT_TRUE(o.IsValid(&error)) << error;
    EXPECT_EQ(CreateClassicalDescriber(o)->Dim(), o.Dim());
    EXPECT_LT(o.Dim(), ClassicalDescriberOptions{}.Dim());
  }
  ClassicalDescriberOptions other;
  other.colour_weight = 0.5f;
  EXPECT_NE(CreateClassicalDescriber(other)->Name(), "classical-v1");
  EXPECT_EQ(CreateClassicalDescriber(other)->Name(), CreateClassicalDescriber(other)->Name());
}

// Issue 14: under a global per-channel gain (a darker exposure with a
// colour cast) "classical-illum-v1" describes each segment (nearly) as on
// the original image, and under a gamma change closer than "classical-v1".
TEST(ClassicalDescriber, IlluminationVariantIsInvariantToChannelGainsAndGamma) {
  const cv::Mat img = Scene();
  const std::vector<Segment> segs = CreateSegmenter({})->Segment(img, "scene.png");
  ASSERT_GT(segs.size(), 3u);
  const auto change = testing::ChangeGainsAndGamma;
  // The lowest cosine over segments between the descriptor of a segment on
  // the original and on the changed image (same masks).
  auto worst = [&](Describer& d, const cv::Mat& changed) {
    const Matrix a = d.Describe(img, segs, "day.png"), b = d.Describe(changed, segs, "changed.png");
    return static_cast<double>((a.array() * b.array()).rowwise().sum().minCoeff());
  };
  const auto classical = CreateDescriber({.method = DescriberMethod::kClassical});
  const auto illum = CreateDescriber({.method = DescriberMethod::kClassicalIllum});
  // A darker exposure with a colour cast: the variant's colour block is
  // invariant, its texture blocks nearly (8-bit quantization).
  const cv::Mat cast = change(img, {0.45, 0.35, 0.25}, 1.0);
  EXPECT_GT(worst(*illum, cast), 0.97);
  EXPECT_LT(worst(*classical, cast), 0.9);
  // Gamma also changes the relative gradient magnitudes within a patch, so
  // the texture blocks move for both; the colour block does not.
  const cv::Mat gamma = change(img, {1, 1, 1}, 1.8);
  EXPECT_GT(worst(*illum, gamma), worst(*classical, gamma) + 0.02)
      << worst(*illum, gamma) << " vs " << worst(*classical, gamma);
}

TEST(ClassicalDescriber, IlluminationVariantIsSelectedByNameAndNamedApart) {
  const auto illum = CreateDescriber({.method = DescriberMethod::kClassicalIllum});
  EXPECT_EQ(illum->Name(), "classical-illum-v1");
  EXPECT_EQ(illum->Dim(), CreateDescriber({.method = DescriberMethod::kClassical})->Dim());
  EXPECT_EQ(CreateClassicalDescriber(IlluminationRobustClassicalOptions())->Name(), "classical-illum-v1");
  ClassicalDescriberOptions tuned = IlluminationRobustClassicalOptions();
  tuned.photometry.target_median = 90;
  const std::string name = CreateClassicalDescriber(tuned)->Name();
  EXPECT_EQ(name.rfind("classical-illum-v1+", 0), 0u) << name;
  tuned.photometry.target_median = 0;  // invalid only when it is used
  std::string error;
  EXPECT_FALSE(tuned.IsValid(&error));
  EXPECT_NE(error.find("ClassicalDescriberOptions.photometry"), std::string::npos) << error;
  EXPECT_NE(error.find("target_median"), std::string::npos) << error;
  tuned.normalize_photometry = false;
  EXPECT_TRUE(tuned.IsValid(&error)) << error;
  EXPECT_EQ(CreateClassicalDescriber(tuned)->Name(), "classical-v1");
}

TEST(ClassicalDescriber, MatchesSameSegmentsAcrossNeighbouringGardensPointFrames) {
  ROBOHOP_REQUIRE_SHARED(shared);
  // day_left frame 100 vs day_right frame 100: most segments' best match
  // among both frames' segments plus a distant frame (10) should lie in the
  // nearby frame rather than the distant one.
  auto load = [&](const std::string& side, int i) {
    char name[64];
    std::snprintf(name, sizeof name, "/Image%03d.jpg", i);
    cv::Mat small;
    cv::resize(ReadImage(shared + "/data/gardens_point/" + side + name), small,
               cv::Size(320, 180), 0, 0, cv::INTER_AREA);
    return small;
  };
  const auto seg = CreateSegmenter({});
  const auto d = CreateClassicalDescriber({});
  auto describe = [&](const cv::Mat& img) { return d->Describe(img, seg->Segment(img, "f"), "f"); };
  const Matrix near_map = describe(load("day_left", 100));
  const Matrix far_map = describe(load("day_left", 10));
  const Matrix query = describe(load("day_right", 100));
  int nearer = 0;
  for (Eigen::Index i = 0; i < query.rows(); ++i)
    nearer += (near_map * query.row(i).transpose()).maxCoeff() >
              (far_map * query.row(i).transpose()).maxCoeff();
  EXPECT_GT(nearer, 0.6 * query.rows()) << nearer << " of " << query.rows();
}

}  // namespace
}  // namespace robohop
