#include "robohop/evaluation/localization_eval.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/simulation/demo_sequence.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

std::vector<FrameObservation> Process(const std::vector<cv::Mat>& images, const MapBuildOptions& o) {
  FrameProcessor p(o);
  std::vector<FrameObservation> out;
  for (const cv::Mat& im : images) out.push_back(p.ProcessImage(im, ""));
  return out;
}

class DemoEval : public ::testing::Test {
 protected:
  void SetUp() override {
    simulation::DemoSequenceOptions demo;
    demo.frames = 40;
    const auto images = simulation::RenderDemoSequence(demo);
    std::vector<cv::Mat> even, odd;
    for (std::size_t i = 0; i < images.size(); ++i) (i % 2 ? odd : even).push_back(images[i]);
    map_ = Process(even, options_.build);
    query_ = Process(odd, options_.build);
  }
  LocalizationEvalOptions options_;
  std::vector<FrameObservation> map_, query_;
};

TEST_F(DemoEval, AlignedSequencesLocalizeWell) {
  options_.radius = 2;
  const auto rows = EvaluateLocalization(map_, query_, options_);
  ASSERT_EQ(rows.size(), 6u);  // layers {0,1,2} x inter {off,on}
  for (const auto& r : rows) {
    EXPECT_EQ(r.query_images, query_.size());
    EXPECT_GT(r.segment_recall_at_1, 0.5) << "layers " << r.layers << " inter " << r.inter;
    EXPECT_GT(r.image_recall_at_1, 0.8) << "layers " << r.layers << " inter " << r.inter;
  }
}

TEST_F(DemoEval, ReversedQueryOrderFails) {
  // The protocol compares the match's frame with the query's index: with the
  // query sequence reversed, almost nothing can be within the radius.
  std::reverse(query_.begin(), query_.end());
  options_.radius = 1;
  options_.inter = {false};
  const auto rows = EvaluateLocalization(map_, query_, options_);
  for (const auto& r : rows) EXPECT_LT(r.image_recall_at_1, 0.3);
}

TEST_F(DemoEval, ThresholdSweepAddsInterEdgesIncrementally) {
  options_.layers = {0, 2};
  options_.inter_thresholds = {std::nullopt, 0.97f, 0.9f, 0.8f, 0.6f};
  const auto rows = EvaluateLocalization(map_, query_, options_);
  ASSERT_EQ(rows.size(), 10u);  // thresholds x layers, threshold-major
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& t = options_.inter_thresholds[i / 2];
    EXPECT_EQ(rows[i].layers, options_.layers[i % 2]);
    EXPECT_EQ(rows[i].inter, t.has_value());
    EXPECT_EQ(rows[i].inter_threshold, t);
  }
  EXPECT_EQ(rows[0].map_inter_edges, 0u);
  EXPECT_EQ(rows[0].query_inter_edges, 0u);
  // A falling threshold only adds edges, and at 0.6 clearly more than at 0.97.
  for (std::size_t i = 4; i < rows.size(); i += 2) {
    EXPECT_GE(rows[i].map_inter_edges, rows[i - 2].map_inter_edges) << i;
    EXPECT_GE(rows[i].query_inter_edges, rows[i - 2].query_inter_edges) << i;
  }
  EXPECT_GT(rows[8].map_inter_edges, rows[2].map_inter_edges);
  // Without aggregation (0 layers) the edges change nothing.
  for (std::size_t i = 2; i < rows.size(); i += 2)
    EXPECT_DOUBLE_EQ(rows[i].segment_recall_at_1, rows[0].segment_recall_at_1);
}

TEST_F(DemoEval, SweepColumnMatchesInterSettingAtTheMapThreshold) {
  options_.layers = {1, 2};
  options_.inter = {false, true};
  const auto legacy = EvaluateLocalization(map_, query_, options_);
  options_.inter_thresholds = {std::nullopt, options_.build.graph.inter_threshold};
  const auto sweep = EvaluateLocalization(map_, query_, options_);
  ASSERT_EQ(legacy.size(), sweep.size());
  for (std::size_t i = 0; i < legacy.size(); ++i) {
    EXPECT_EQ(legacy[i].inter, sweep[i].inter);
    EXPECT_EQ(legacy[i].inter_threshold, sweep[i].inter_threshold);
    EXPECT_DOUBLE_EQ(legacy[i].segment_recall_at_1, sweep[i].segment_recall_at_1);
    EXPECT_DOUBLE_EQ(legacy[i].image_recall_at_1, sweep[i].image_recall_at_1);
  }
}

TEST(LocalizationEvalOptions, ThresholdValidation) {
  LocalizationEvalOptions o;
  std::string error;
  o.inter_thresholds = {std::nullopt, 0.5f};
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.inter = {};
  EXPECT_TRUE(o.IsValid(&error)) << error;  // the sweep replaces `inter`
  o.inter_thresholds = {1.5f};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("inter_thresholds"), std::string::npos);
  o.inter_thresholds = {std::nanf("")};
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(LocalizationEvalOptions, Validation) {
  LocalizationEvalOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.radius = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("radius"), std::string::npos);
  o.radius = 5;
  o.layers = {};
  EXPECT_FALSE(o.IsValid(&error));
  o.layers = {12};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("layers"), std::string::npos);
}

// The acceptance protocol on real data: Gardens Point day_left (map) vs
// day_right (query), radius 5. Aggregation with inter edges must reach 0.70
// segment-level Recall@1 at 2 layers and grow with the layers.
TEST(GardensPoint, SegmentRecallGrowsWithLayersAndReachesTarget) {
  ROBOHOP_REQUIRE_SHARED(shared);
  LocalizationEvalOptions options;
  const auto left = ListImages({shared + "/data/gardens_point/day_left"});
  const auto right = ListImages({shared + "/data/gardens_point/day_right"});
  const auto map = ProcessImageFiles(left, options.build);
  const auto query = ProcessImageFiles(right, options.build, {map[0].frame.width, map[0].frame.height});
  const auto rows = EvaluateLocalization(map, query, options);
  double with_inter[3] = {0, 0, 0};
  for (const auto& r : rows) {
    std::printf("layers %d inter %d: segment R@1 %.3f image R@1 %.3f\n", r.layers, int(r.inter),
                r.segment_recall_at_1, r.image_recall_at_1);
    if (r.inter) with_inter[r.layers] = r.segment_recall_at_1;
  }
  EXPECT_GE(with_inter[2], 0.70);
  EXPECT_GT(with_inter[1], with_inter[0]);
  EXPECT_GT(with_inter[2], with_inter[1]);
}

}  // namespace
}  // namespace robohop
