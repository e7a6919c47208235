#include "robohop/simulation/demo_sequence.h"

#include <map>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"

namespace robohop::simulation {
namespace {

double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

std::set<int> Ids(const cv::Mat& mask) {
  std::set<int> ids;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) ids.insert(mask.at<std::int32_t>(y, x));
  ids.erase(0);
  return ids;
}

TEST(DemoSequence, DefaultOptionsAreValid) {
  std::string error;
  EXPECT_TRUE(DemoSequenceOptions{}.IsValid(&error)) << error;
}

TEST(DemoSequence, RendersRequestedSizeAndCount) {
  DemoSequenceOptions o;
  o.frames = 5;
  o.width = 200;
  o.height = 100;
  o.objects = 6;
  const auto images = RenderDemoSequence(o);
  ASSERT_EQ(images.size(), 5u);
  for (const cv::Mat& im : images) {
    EXPECT_EQ(im.type(), CV_8UC3);
    EXPECT_EQ(im.cols, 200);
    EXPECT_EQ(im.rows, 100);
  }
}

TEST(DemoSequence, SameSeedGivesIdenticalPixelsOtherSeedDiffers) {
  DemoSequenceOptions o;
  o.frames = 4;
  const auto a = RenderDemoSequence(o);
  const auto b = RenderDemoSequence(o);
  o.seed = 2;
  const auto c = RenderDemoSequence(o);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(cv::norm(a[i], b[i], cv::NORM_INF), 0.0) << "frame " << i;
    EXPECT_GT(MeanAbsDiff(a[i], c[i]), 5.0) << "frame " << i;
  }
}

// Zero-mean normalized cross-correlation of the lightly blurred grey images:
// 1 for identical views, near 0 for unrelated ones.
double Similarity(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat ga, gb;
  cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
  cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
  ga.convertTo(ga, CV_64F);
  gb.convertTo(gb, CV_64F);
  cv::GaussianBlur(ga, ga, {0, 0}, 2.0);
  cv::GaussianBlur(gb, gb, {0, 0}, 2.0);
  ga -= cv::mean(ga)[0];
  gb -= cv::mean(gb)[0];
  return ga.dot(gb) / std::sqrt(ga.dot(ga) * gb.dot(gb));
}

TEST(DemoSequence, ConsecutiveFramesAreMuchMoreAlikeThanFirstAndLast) {
  const auto images = RenderDemoSequence({});
  double worst_step = 1;
  for (std::size_t i = 0; i + 1 < images.size(); ++i)
    worst_step = std::min(worst_step, Similarity(images[i], images[i + 1]));
  const double ends = Similarity(images.front(), images.back());
  EXPECT_GT(worst_step, 0.6) << "least similar consecutive pair: " << worst_step;
  EXPECT_GT(worst_step, ends + 0.3) << "consecutive " << worst_step << " vs first-last " << ends;
}

TEST(DemoSequence, ImagesAreTexturedAndColourful) {
  const auto images = RenderDemoSequence({});
  cv::Mat hsv;
  cv::cvtColor(images[0], hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  cv::Scalar mean, stddev;
  cv::meanStdDev(images[0], mean, stddev);
  EXPECT_GT(stddev[0], 20.0);  // not a flat image
  double max_sat;
  cv::minMaxLoc(ch[1], nullptr, &max_sat);
  EXPECT_GT(max_sat, 120.0);  // saturated objects
}

TEST(DemoSequence, InvalidOptionsThrowNamingTheField) {
  auto expect_throw = [](DemoSequenceOptions o, const std::string& field) {
    std::string error;
    EXPECT_FALSE(o.IsValid(&error));
    EXPECT_NE(error.find(field), std::string::npos) << error;
    try {
      RenderDemoSequence(o);
      ADD_FAILURE() << "no throw for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    EXPECT_THROW(RenderDemoInstanceMasks(o), Error);
  };
  DemoSequenceOptions o;
  o.frames = 1;
  expect_throw(o, "frames");
  o = {};
  o.width = 10;
  expect_throw(o, "width");
  o = {};
  o.height = 0;
  expect_throw(o, "height");
  o = {};
  o.objects = 0;
  expect_throw(o, "objects");
  o = {};
  o.frames = 100000;
  o.width = o.height = 8192;
  expect_throw(o, "frames * width * height");
}

TEST(DemoInstanceMasks, ShapeAndIdRange) {
  DemoSequenceOptions o;
  o.frames = 3;
  const auto masks = RenderDemoInstanceMasks(o);
  ASSERT_EQ(masks.size(), 3u);
  for (const cv::Mat& m : masks) {
    EXPECT_EQ(m.type(), CV_32S);
    EXPECT_EQ(m.size(), cv::Size(o.width, o.height));
    double lo, hi;
    cv::minMaxLoc(m, &lo, &hi);
    EXPECT_GE(lo, 0);
    EXPECT_LE(hi, o.objects);
    EXPECT_GE(Ids(m).size(), 3u);
  }
}

// Each object region is uniform in identity: its pixels look alike and differ
// from the pixels just outside it (the masks follow the rendered edges).
TEST(DemoInstanceMasks, MatchRenderedObjectRegions) {
  const DemoSequenceOptions o;
  const auto images = RenderDemoSequence(o);
  const auto masks = RenderDemoInstanceMasks(o);
  int checked = 0;
  for (std::size_t f = 0; f < images.size(); f += 6) {
    cv::Mat lab;
    images[f].convertTo(lab, CV_32FC3, 1.0 / 255);
    cv::cvtColor(lab, lab, cv::COLOR_BGR2Lab);
    for (int id : Ids(masks[f])) {
      const cv::Mat inside = masks[f] == id;
      if (cv::countNonZero(inside) < 400) continue;
      cv::Mat grown, ring;
      cv::dilate(inside, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
      cv::Mat core;
      cv::erode(inside, core, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
      ring = grown & ~inside;
      if (cv::countNonZero(ring) == 0 || cv::countNonZero(core) == 0) continue;
      const cv::Scalar in_mean = cv::mean(lab, core), out_mean = cv::mean(lab, ring);
      const double de = std::hypot(in_mean[0] - out_mean[0], in_mean[1] - out_mean[1], in_mean[2] - out_mean[2]);
      EXPECT_GT(de, 8.0) << "frame " << f << " object " << id;
      ++checked;
    }
    // Background (id 0) is the low-saturation wall and floor.
    cv::Mat hsv;
    cv::cvtColor(images[f], hsv, cv::COLOR_BGR2HSV);
    std::vector<cv::Mat> ch;
    cv::split(hsv, ch);
    EXPECT_LT(cv::mean(ch[1], masks[f] == 0)[0], 60.0);
    EXPECT_GT(cv::mean(ch[1], masks[f] != 0)[0], 80.0);
  }
  EXPECT_GE(checked, 10);
}

TEST(DemoInstanceMasks, ObjectsPersistAcrossFramesAndEnterAndLeave) {
  const DemoSequenceOptions o;
  const auto masks = RenderDemoInstanceMasks(o);
  // Visible objects mostly stay visible from one frame to the next, with a
  // similar area.
  int kept = 0, total = 0;
  for (std::size_t f = 0; f + 1 < masks.size(); ++f) {
    for (int id : Ids(masks[f])) {
      const int a = cv::countNonZero(masks[f] == id);
      if (a < 200) continue;
      const int b = cv::countNonZero(masks[f + 1] == id);
      ++total;
      if (b > 0.6 * a && b < 1.6 * a) ++kept;
    }
  }
  ASSERT_GT(total, 0);
  EXPECT_GT(static_cast<double>(kept) / total, 0.9) << kept << " / " << total;
  const auto first = Ids(masks.front()), last = Ids(masks.back());
  int left = 0, entered = 0;
  for (int id : first) left += !last.count(id);
  for (int id : last) entered += !first.count(id);
  EXPECT_GT(left, 0);
  EXPECT_GT(entered, 0);
}

TEST(DemoInstanceMasks, ObjectsGrowAsTheCameraApproaches) {
  const DemoSequenceOptions o;
  const auto masks = RenderDemoInstanceMasks(o);
  // Over the sequence an object fully visible in two frames is larger in the
  // later frame (the camera moves forward).
  int grew = 0, compared = 0;
  for (int id = 1; id <= o.objects; ++id) {
    const cv::Mat a = masks[4] == id, b = masks[10] == id;
    cv::Rect ra = cv::boundingRect(a), rb = cv::boundingRect(b);
    auto interior = [&](const cv::Rect& r) {
      return r.area() > 100 && r.x > 0 && r.y > 0 && r.br().x < o.width && r.br().y < o.height;
    };
    if (!interior(ra) || !interior(rb)) continue;
    ++compared;
    grew += rb.height > ra.height;
  }
  ASSERT_GT(compared, 0);
  EXPECT_EQ(grew, compared);
}

}  // namespace
}  // namespace robohop::simulation
