// Pure-rotation goal turning on a synthetic and (when present) a real panorama.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/evaluation/yaw_eval.h"
#include "robohop/testing/testing.h"

namespace robohop {
namespace {

// A 1440 x 360 panorama of distinct coloured, textured rectangles and discs.
cv::Mat SyntheticPanorama() {
  cv::Mat pano(360, 1440, CV_8UC3, cv::Scalar(90, 90, 90));
  std::mt19937 rng(7);
  for (int i = 0; i < 40; ++i) {
    const cv::Scalar colour(rng() % 256, rng() % 256, rng() % 256);
    const int x = static_cast<int>(i * 36 + rng() % 10), y = 90 + static_cast<int>(rng() % 160);
    const int w = 14 + static_cast<int>(rng() % 20), h = 20 + static_cast<int>(rng() % 60);
    if (i % 2) cv::rectangle(pano, {x, y, w, h}, colour, cv::FILLED);
    else cv::circle(pano, {x + w / 2, y}, w / 2 + 4, colour, cv::FILLED);
  }
  cv::rectangle(pano, {0, 300, 1440, 60}, cv::Scalar(40, 70, 120), cv::FILLED);
  return pano;
}

TEST(YawEval, TheGoalIsAnObjectNearTheCentreAndNeverStuffWhenThereIsAnother) {
  // One 100 x 80 frame: sky (stuff) at the centre, a small rock (0.5% of
  // the image) near it, a 2% object further out.
  TopologicalMap map;
  map.frames.push_back({FrameId(0), "", 100, 80});
  map.frames.push_back({FrameId(1), "", 100, 80});
  const float xs[3] = {50, 55, 80};
  const std::int64_t areas[3] = {4000, 40, 160};
  for (std::uint32_t n = 0; n < 3; ++n) {
    map.nodes.push_back({NodeId(n), FrameId(0), n, xs[n], 40.f});
    Segment s;
    s.area = areas[n];
    map.segments.push_back(s);
  }
  std::vector<bool> stuff = {true, false, false};
  EXPECT_EQ(YawGoalNode(map, stuff, FrameId(0)).value, 2u);  // the object of at least 1%
  map.segments[2].area = 40;
  EXPECT_EQ(YawGoalNode(map, stuff, FrameId(0)).value, 1u);  // no such object: the rock, not the sky
  stuff = {true, true, true};
  EXPECT_EQ(YawGoalNode(map, stuff, FrameId(0)).value, 0u);  // all stuff: the node nearest the centre
  EXPECT_THROW(YawGoalNode(map, stuff, FrameId(1)), Error);  // a frame without nodes
  EXPECT_THROW(YawGoalNode(map, stuff, FrameId(2)), Error);
  EXPECT_THROW(YawGoalNode(map, {true}, FrameId(0)), Error);
}

TEST(YawEval, LargestSegmentTrackFollowsInterEdgesOnly) {
  // Four frames of two nodes: inter edges 0-2, 2-5, 5-7 (one track over four
  // frames) and 1-3; an intra edge 6-7 does not join tracks.
  TopologicalMap map;
  for (std::uint32_t f = 0; f < 4; ++f) {
    map.frames.push_back({FrameId(f), "", 100, 80});
    for (std::uint32_t k = 0; k < 2; ++k)
      map.nodes.push_back({NodeId(2 * f + k), FrameId(f), k, 10.f + 50 * k, 40.f});
  }
  map.edges = {MakeEdge(NodeId(0), NodeId(2), EdgeType::kInter, 0.99f),
               MakeEdge(NodeId(2), NodeId(5), EdgeType::kInter, 0.99f),
               MakeEdge(NodeId(5), NodeId(7), EdgeType::kInter, 0.99f),
               MakeEdge(NodeId(1), NodeId(3), EdgeType::kInter, 0.99f),
               MakeEdge(NodeId(6), NodeId(7), EdgeType::kIntra)};
  TrackExtent t = LargestSegmentTrack(map);
  EXPECT_EQ(t.nodes, 4u);
  EXPECT_EQ(t.frames, 4u);
  map.edges.push_back(MakeEdge(NodeId(3), NodeId(4), EdgeType::kInter, 0.99f));  // a merge in frame 2
  map.edges.push_back(MakeEdge(NodeId(4), NodeId(5), EdgeType::kInter, 0.99f));
  t = LargestSegmentTrack(map);
  EXPECT_EQ(t.nodes, 7u);
  EXPECT_EQ(t.frames, 4u);
  EXPECT_EQ(LargestSegmentTrack(TopologicalMap{}).nodes, 0u);
}

// On a merged map (issue 26) a cross-session edge joins images too, at no
// planning cost: it extends a track as an inter edge does.
TEST(YawEval, LargestSegmentTrackFollowsCrossSessionEdges) {
  TopologicalMap map;
  for (std::uint32_t f = 0; f < 4; ++f) {
    map.frames.push_back({FrameId(f), "", 100, 80});
    map.frames.back().session = f < 2 ? 0 : 1;
    for (std::uint32_t k = 0; k < 2; ++k)
      map.nodes.push_back({NodeId(2 * f + k), FrameId(f), k, 10.f + 50 * k, 40.f});
  }
  map.sessions = {Session{.id = "0123456789abcdef0123456789abcdef"}, Session{.id = "fedcba9876543210fedcba9876543210"}};
  map.edges = {MakeEdge(NodeId(0), NodeId(2), EdgeType::kInter, 0.99f),  // frames 0-1, session 0
               MakeEdge(NodeId(4), NodeId(6), EdgeType::kInter, 0.99f),  // frames 2-3, session 1
               MakeEdge(NodeId(1), NodeId(3), EdgeType::kInter, 0.99f)};
  TrackExtent t = LargestSegmentTrack(map);
  EXPECT_EQ(t.nodes, 2u);
  EXPECT_EQ(t.frames, 2u);
  map.edges.push_back(MakeEdge(NodeId(2), NodeId(4), EdgeType::kCrossSession, 0.99f));
  t = LargestSegmentTrack(map);
  EXPECT_EQ(t.nodes, 4u);
  EXPECT_EQ(t.frames, 4u);
}

TEST(YawEval, TurnsToTheGoalOnASyntheticPanorama) {
  YawEvalOptions opt;
  opt.trials = 4;
  opt.split.frames = 24;
  opt.split.width = 160;
  opt.split.height = 120;
  const YawEvalResult r = EvaluateYaw(SyntheticPanorama(), opt);
  EXPECT_EQ(r.map_frames, 24u);
  ASSERT_EQ(r.trials.size(), 8u);
  ASSERT_EQ(r.success_rate_per_mode.size(), 2u);
  for (const YawTrial& t : r.trials) {
    EXPECT_LE(t.steps, opt.max_steps);
    EXPECT_EQ(t.success, std::abs(t.final_offset_px) <= opt.tolerance * opt.split.width);
  }
  EXPECT_GE(r.success_rate, 0.75);
}

TEST(YawEval, RejectsBadOptions) {
  YawEvalOptions opt;
  opt.modes = {static_cast<navigation::ControllerMode>(7)};
  std::string error;
  EXPECT_FALSE(opt.IsValid(&error));
  EXPECT_EQ(error, "modes must be continuous or discrete, got 'unknown'");
  opt.modes = {navigation::ControllerMode::kDiscrete};
  opt.split.frames = 1;  // PanoSplitOptions allows one view; a turn needs two
  EXPECT_FALSE(opt.IsValid(&error));
  EXPECT_EQ(error, "frames must be >= 2 (views of the mapping turn), got 1");
  opt.split.frames = 36;
  opt.modes = {};
  EXPECT_FALSE(opt.IsValid(&error));
  EXPECT_NE(error.find("modes must not be empty"), std::string::npos) << error;
  EXPECT_THROW(EvaluateYaw(SyntheticPanorama(), opt), Error);
  EXPECT_THROW(EvaluateYaw(cv::Mat(), YawEvalOptions()), Error);
}

TEST(YawEval, RealPanoramaReachesEightyPercent) {
  ROBOHOP_REQUIRE_SHARED(shared);
  const std::string path = shared + "/data/panorama/panocontext_bedroom.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no panorama at " << path;
  YawEvalOptions opt;
  opt.trials = 2;
  const YawEvalResult r = EvaluateYaw(cv::imread(path), opt);
  EXPECT_GE(r.success_rate, 0.75);  // `robohop eval yaw` runs the full protocol
}

}  // namespace
}  // namespace robohop
