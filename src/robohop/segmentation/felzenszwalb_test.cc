#include "robohop/segmentation/felzenszwalb.h"

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/segmentation/label_segments.h"
#include "robohop/segmentation/segmenter.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

double IoU(const RleMask& rle, const cv::Mat& truth) {
  const cv::Mat m = DecodeMask(rle);
  const double inter = cv::countNonZero(m & truth);
  const double uni = cv::countNonZero(m | truth);
  return uni > 0 ? inter / uni : 0.0;
}

cv::Mat Rectangles(std::vector<cv::Rect>* rects_out) {
  const int h = 180, w = 320;
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(40, 40, 40));
  const std::vector<cv::Rect> rects = {{20, 20, 100, 60}, {180, 30, 110, 50},
                                       {40, 110, 80, 50}, {200, 100, 90, 70}};
  const std::vector<cv::Scalar> colours = {
      {200, 30, 30}, {30, 200, 30}, {30, 30, 200}, {200, 200, 60}};
  for (std::size_t i = 0; i < rects.size(); ++i) image(rects[i]).setTo(colours[i]);
  cv::RNG rng(1);
  cv::Mat noise(h, w, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 6);
  image += noise;
  *rects_out = rects;
  return image;
}

TEST(Felzenszwalb, FindsFlatColouredRectangles) {
  const int h = 180, w = 320;
  std::vector<cv::Rect> rects;
  const cv::Mat image = Rectangles(&rects);
  const auto segmenter = CreateSegmenter({});
  const std::vector<Segment> segments = segmenter->Segment(image, "synthetic.png");
  ASSERT_GE(segments.size(), rects.size() + 1);  // rectangles + background
  for (std::size_t i = 0; i < rects.size(); ++i) {
    cv::Mat truth(h, w, CV_8UC1, cv::Scalar(0));
    truth(rects[i]).setTo(255);
    double best = 0;
    for (const Segment& s : segments) best = std::max(best, IoU(s.mask, truth));
    EXPECT_GT(best, 0.9) << "rectangle " << i;
  }
  for (const Segment& s : segments) {
    EXPECT_EQ(s.mask.height, h);
    EXPECT_EQ(s.mask.width, w);
    EXPECT_GE(s.area, 0.002 * h * w);
  }
}

// Blur at sharp edges leaves 1-px rings of intermediate colour as their own
// components; the sliver pass merges them into the adjacent regions.
TEST(Felzenszwalb, SliverPassRemovesEdgeRings) {
  std::vector<cv::Rect> rects;
  const cv::Mat image = Rectangles(&rects);
  auto thin_count = [](const cv::Mat& labels) {
    int thin = 0;
    for (const Segment& s : SegmentsFromLabels(labels)) thin += s.bbox.width <= 2 || s.bbox.height <= 2;
    return thin;
  };
  FelzenszwalbParams p;
  p.sliver_fraction = 0;
  const cv::Mat raw = FelzenszwalbLabels(image, p);
  p.sliver_fraction = 0.2;
  const cv::Mat merged = FelzenszwalbLabels(image, p);
  EXPECT_GT(thin_count(raw), 4);
  EXPECT_EQ(thin_count(merged), 0);
  double min_v, max_v;
  cv::minMaxLoc(merged, &min_v, &max_v);
  EXPECT_EQ(static_cast<std::size_t>(max_v) + 1, SegmentsFromLabels(merged).size());  // compact
}

TEST(Felzenszwalb, MasksAreDisjointAndDropSmallOnes) {
  cv::Mat image(90, 160, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);  // pure noise: many tiny regions
  SegmenterOptions o;
  o.felzenszwalb_min_size = 1;
  o.min_area_fraction = 0.01;
  const std::vector<Segment> segments = CreateSegmenter(o)->Segment(image, "noise.png");
  cv::Mat cover(90, 160, CV_8UC1, cv::Scalar(0));
  for (const Segment& s : segments) {
    EXPECT_GE(s.area, 0.01 * 90 * 160);
    const cv::Mat m = DecodeMask(s.mask);
    EXPECT_EQ(cv::countNonZero(cover & m), 0);
    cover |= m;
  }
}

// Rand index of two labelings on random pixel pairs: the fraction of pairs
// on which they agree about "same segment".
double RandIndex(const cv::Mat& a, const cv::Mat& b) {
  std::mt19937 rng(11);
  const int n = a.rows * a.cols;
  std::uniform_int_distribution<int> pick(0, n - 1);
  int agree = 0;
  const int pairs = 200000;
  for (int i = 0; i < pairs; ++i) {
    const int p = pick(rng), q = pick(rng);
    const bool sa = a.at<int>(p / a.cols, p % a.cols) == a.at<int>(q / a.cols, q % a.cols);
    const bool sb = b.at<int>(p / b.cols, p % b.cols) == b.at<int>(q / b.cols, q % b.cols);
    agree += sa == sb;
  }
  return static_cast<double>(agree) / pairs;
}

cv::Mat SmoothRandomImage(int h, int w, int seed) {
  cv::RNG rng(seed);
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(90, 120, 150));
  for (int i = 0; i < 25; ++i) {
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
    cv::circle(image, {rng.uniform(0, w), rng.uniform(0, h)}, rng.uniform(5, 40), colour,
               cv::FILLED);
  }
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.5);
  cv::Mat noise(h, w, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 12);
  return image + noise;
}

TEST(Felzenszwalb, AgreesWithOpenCvGraphSegmentation) {
  for (int seed = 0; seed < 3; ++seed) {
    const cv::Mat image = SmoothRandomImage(120, 200, seed);
    cv::Mat reference;
    cv::ximgproc::segmentation::createGraphSegmentation(0.8, 300, 50)->processImage(image,
                                                                                  reference);
    const cv::Mat ours = FelzenszwalbLabels(image, {300, 0.8, 50});
    EXPECT_GT(RandIndex(ours, reference), 0.97) << "seed " << seed;
  }
}

TEST(Felzenszwalb, AgreesWithOpenCvOnGardensPoint) {
  ROBOHOP_REQUIRE_SHARED(shared);
  cv::Mat image;
  cv::resize(ReadImage(shared + "/data/gardens_point/day_left/Image100.jpg"), image,
             cv::Size(320, 180), 0, 0, cv::INTER_AREA);
  const SegmenterOptions d;
  cv::Mat reference;
  cv::ximgproc::segmentation::createGraphSegmentation(
      d.felzenszwalb_sigma, static_cast<float>(d.felzenszwalb_k), d.felzenszwalb_min_size)
      ->processImage(image, reference);
  const cv::Mat ours =
      FelzenszwalbLabels(image, {d.felzenszwalb_k, d.felzenszwalb_sigma, d.felzenszwalb_min_size});
  EXPECT_GT(RandIndex(ours, reference), 0.95);
  FelzenszwalbWorkspace ws;
  FelzenszwalbLabels(SmoothRandomImage(90, 160, 7), {}, &ws);  // leave other-sized buffers in ws
  const cv::Mat again =
      FelzenszwalbLabels(image, {d.felzenszwalb_k, d.felzenszwalb_sigma, d.felzenszwalb_min_size}, &ws);
  EXPECT_EQ(cv::countNonZero(again != ours), 0);  // workspace reuse changes nothing
  const std::vector<Segment> segments = CreateSegmenter(d)->Segment(image, "Image100.jpg");
  EXPECT_GE(segments.size(), 20u);
  EXPECT_LE(segments.size(), 80u);
}

TEST(Felzenszwalb, RejectsEmptyImageNamingIt) {
  try {
    CreateSegmenter({})->Segment(cv::Mat(), "frame_007.jpg");
    FAIL() << "expected robohop::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_007.jpg"), std::string::npos);
  }
}

}  // namespace
}  // namespace robohop
