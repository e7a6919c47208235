#include <cstdlib>
#include <utility>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/visualization/draw.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

using testing::GradientImage;

int Diff(const cv::Mat& a, const cv::Mat& b, int x, int y) {
  const cv::Vec3b p = a.at<cv::Vec3b>(y, x), q = b.at<cv::Vec3b>(y, x);
  return std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]);
}

// `frames` frames of `size`; frame t holds node 2t (a square drifting right)
// and node 2t+1 (a disc drifting left), with an intra edge between them and
// inter edges to the same object in frame t+1.
TopologicalMap DriftMap(int frames, cv::Size size = {160, 120}) {
  TopologicalMap map;
  const double s = size.width / 160.0;
  for (int t = 0; t < frames; ++t) {
    testing::AddFrame(map, size);
    testing::AddRect(map, cv::Rect(cv::Point(static_cast<int>((10 + 2 * t) * s), static_cast<int>(30 * s)),
                                   cv::Size(static_cast<int>(40 * s), static_cast<int>(40 * s))));
    testing::AddDisc(map, {static_cast<int>((120 - 2 * t) * s), static_cast<int>(80 * s)},
                     static_cast<int>(18 * s));
    const auto n = static_cast<std::uint32_t>(2 * t);
    map.edges.push_back(MakeEdge(NodeId(n), NodeId(n + 1), EdgeType::kIntra));
    if (t > 0) {
      map.edges.push_back(MakeEdge(NodeId(n - 2), NodeId(n), EdgeType::kInter, 0.9f));
      map.edges.push_back(MakeEdge(NodeId(n - 1), NodeId(n + 1), EdgeType::kInter, 0.8f));
    }
  }
  testing::FinishMap(map);
  return map;
}

// Follows the square up to frame `hop_frame`, hops to the disc there, and
// follows the disc to the last frame.
PlanResult HopPlan(const TopologicalMap& map, int hop_frame) {
  PlanResult plan;
  plan.status = PlanResult::Status::kFound;
  const int frames = static_cast<int>(map.NumFrames());
  for (int t = 0; t <= hop_frame; ++t) plan.nodes.push_back(NodeId(2 * t));
  for (int t = hop_frame; t < frames; ++t) plan.nodes.push_back(NodeId(2 * t + 1));
  for (std::size_t i = 0; i + 1 < plan.nodes.size(); ++i) {
    const bool hop = i == static_cast<std::size_t>(hop_frame);
    plan.edges.push_back({hop ? EdgeType::kIntra : EdgeType::kInter, hop ? 1 : 0});
  }
  plan.cost = 1;
  plan.tracks = {{0, static_cast<std::size_t>(hop_frame)},
                 {static_cast<std::size_t>(hop_frame) + 1, plan.nodes.size() - 1}};
  return plan;
}

// DriftMap with frames [from, frames) in a second session, "night" (the
// first is "day"); the inter edges between the two typed cross-session.
TopologicalMap TwoSessionDriftMap(int frames, int from) {
  TopologicalMap map = DriftMap(frames);
  map.sessions = {Session{.id = NewSessionId(), .name = "day"}, Session{.id = NewSessionId(), .name = "night"}};
  for (int t = from; t < frames; ++t) map.frames[static_cast<std::size_t>(t)].session = 1;
  for (Edge& e : map.edges)
    if (e.type == EdgeType::kInter && map.frames[map.nodes[e.source.value].frame.value].session !=
                                          map.frames[map.nodes[e.target.value].frame.value].session)
      e.type = EdgeType::kCrossSession;
  map.Validate();
  return map;
}

// `plan` with its steps between sessions of `map` typed as the planner types them.
PlanResult Typed(const TopologicalMap& map, PlanResult plan) {
  for (std::size_t i = 0; i < plan.edges.size(); ++i)
    if (plan.edges[i].type == EdgeType::kInter &&
        map.frames[map.nodes[plan.nodes[i].value].frame.value].session !=
            map.frames[map.nodes[plan.nodes[i + 1].value].frame.value].session)
      plan.edges[i].type = EdgeType::kCrossSession;
  return plan;
}

std::vector<cv::Mat> Images(const TopologicalMap& map, const PlanResult& plan) {
  std::vector<cv::Mat> images;
  for (FrameId f : PlanFrames(map, plan))
    images.push_back(GradientImage({map.frames[f.value].width, map.frames[f.value].height}));
  return images;
}

TEST(PlanFrames, DistinctFramesInOrderOfFirstVisit) {
  const TopologicalMap map = DriftMap(4);
  const PlanResult plan = HopPlan(map, 2);  // frames 0 1 2 2 3
  EXPECT_EQ(PlanFrames(map, plan),
            (std::vector<FrameId>{FrameId(0), FrameId(1), FrameId(2), FrameId(3)}));
  PlanResult back;
  back.status = PlanResult::Status::kFound;
  back.nodes = {NodeId(2), NodeId(0), NodeId(1), NodeId(3), NodeId(2)};  // 1 0 0 1 1
  EXPECT_EQ(PlanFrames(map, back), (std::vector<FrameId>{FrameId(1), FrameId(0)}));
  EXPECT_TRUE(PlanFrames(map, PlanResult{}).empty());
  back.nodes.push_back(NodeId(99));
  EXPECT_THROW(PlanFrames(map, back), Error);
}

TEST(PlanPanels, KeepsEndsAndHopFramesThenSpreadsTheRest) {
  const TopologicalMap map = DriftMap(20);
  const PlanResult plan = HopPlan(map, 7);
  const auto all = PlanPanels(map, plan, 30);
  EXPECT_EQ(all.size(), 20u);
  const auto five = PlanPanels(map, plan, 5);
  ASSERT_EQ(five.size(), 5u);
  EXPECT_EQ(five.front(), 0u);
  EXPECT_EQ(five.back(), 19u);
  EXPECT_NE(std::find(five.begin(), five.end(), 7u), five.end());
  EXPECT_TRUE(std::is_sorted(five.begin(), five.end()));
  EXPECT_EQ(std::adjacent_find(five.begin(), five.end()), five.end());
  // The other two are spread out: no two chosen frames closer than 3 apart.
  for (std::size_t i = 1; i < five.size(); ++i) EXPECT_GE(five[i] - five[i - 1], 3u);
  EXPECT_EQ(PlanPanels(map, plan, 1), (std::vector<std::size_t>{0}));
  EXPECT_THROW(PlanPanels(map, plan, 0), Error);
}

TEST(PlanPanels, KeepsBothFramesOfACrossSessionStep) {
  const TopologicalMap one = DriftMap(20), two = TwoSessionDriftMap(20, 10);
  const PlanResult plan = HopPlan(one, 5);  // frames 0-19, a hop in frame 5
  EXPECT_EQ(PlanPanels(one, plan, 3), (std::vector<std::size_t>{0, 5, 19}));
  // The step from frame 9 (day) to frame 10 (night) comes before the hop.
  EXPECT_EQ(PlanPanels(two, Typed(two, plan), 4), (std::vector<std::size_t>{0, 9, 10, 19}));
  EXPECT_EQ(PlanPanels(two, Typed(two, plan), 5), (std::vector<std::size_t>{0, 5, 9, 10, 19}));
}

TEST(DrawPlan, LaysPanelsOutInAGridOfUpToFourColumns) {
  const TopologicalMap map = DriftMap(6);
  const PlanResult plan = HopPlan(map, 2);
  const auto images = Images(map, plan);
  const cv::Mat six = DrawPlan(map, plan, images);
  EXPECT_EQ(six.type(), CV_8UC3);
  EXPECT_EQ(six.cols, 4 * 160 + 3 * kPlanPanelGap);
  EXPECT_EQ(six.rows, 2 * 120 + 1 * kPlanPanelGap);
  const cv::Mat three = DrawPlan(map, plan, images, 3);
  EXPECT_EQ(three.cols, 3 * 160 + 2 * kPlanPanelGap);
  EXPECT_EQ(three.rows, 120);
  const cv::Mat one = DrawPlan(map, plan, images, 1);
  EXPECT_EQ(one.size(), cv::Size(160, 120));
}

TEST(DrawPlan, ScalesLargeFramesDownToTheMaximumPanelWidth) {
  const TopologicalMap map = DriftMap(5, {1280, 720});
  const PlanResult plan = HopPlan(map, 1);
  const cv::Mat out = DrawPlan(map, plan, std::vector<cv::Mat>(5));  // gray images
  EXPECT_EQ(out.cols, 4 * kPlanMaxPanelWidth + 3 * kPlanPanelGap);
  EXPECT_EQ(out.rows, 2 * 360 + kPlanPanelGap);
}

TEST(DrawPlan, HighlightsOnlyTheChosenSegments) {
  const TopologicalMap map = DriftMap(6);
  const PlanResult plan = HopPlan(map, 2);
  const auto images = Images(map, plan);
  const cv::Mat out = DrawPlan(map, plan, images);
  // Panel 1 (frame 1) holds step 1: the square (node 2) is chosen, the disc
  // (node 3) is not.
  const cv::Mat panel = out(cv::Rect(160 + kPlanPanelGap, 0, 160, 120));
  const Segment& square = map.segments[2];
  EXPECT_GT(Diff(panel, images[1], square.bbox.x + 4, square.bbox.y + square.bbox.height - 5), 30);
  const Segment& disc = map.segments[3];
  EXPECT_EQ(Diff(panel, images[1], static_cast<int>(disc.centroid_x), static_cast<int>(disc.centroid_y)), 0);
  EXPECT_EQ(Diff(panel, images[1], 80, 105), 0);  // background, away from labels and borders
}

TEST(DrawPlan, DrawsTheHopAsAnArrowBetweenCentroids) {
  const TopologicalMap map = DriftMap(6);
  const PlanResult plan = HopPlan(map, 2);
  const auto images = Images(map, plan);
  const cv::Mat out = DrawPlan(map, plan, images);
  const cv::Mat panel = out(cv::Rect(2 * (160 + kPlanPanelGap), 0, 160, 120));  // frame 2
  const cv::Point2f p(map.nodes[4].x, map.nodes[4].y), q(map.nodes[5].x, map.nodes[5].y);
  int white = 0, samples = 0;
  for (double t = 0.4; t <= 0.6; t += 0.02, ++samples) {
    const cv::Point2f s = p + static_cast<float>(t) * (q - p);
    const cv::Vec3b v = panel.at<cv::Vec3b>(static_cast<int>(std::lround(s.y)), static_cast<int>(std::lround(s.x)));
    white += v[0] > 200 && v[1] > 200 && v[2] > 200;
  }
  EXPECT_GE(white, samples - 1) << white << " of " << samples;
  if (std::getenv("ROBOHOP_VIS_DEMO_DIR")) WriteImage(std::string(std::getenv("ROBOHOP_VIS_DEMO_DIR")) + "/vis_test_hop.png", out);
  // No arrow in frame 1, which has no hop: the same spot is the gradient.
  const cv::Mat panel1 = out(cv::Rect(160 + kPlanPanelGap, 0, 160, 120));
  const cv::Point2f mid = 0.5f * (p + q);
  EXPECT_EQ(Diff(panel1, images[1], static_cast<int>(mid.x), static_cast<int>(mid.y)), 0);
}

// Issue 26: a step between sessions is marked in magenta dashes: a box
// around both its segments, the border of the panel it reaches, and a legend
// entry in panel 0; the same plan on a one-session map has none.
TEST(DrawPlan, MarksTheCrossSessionStepInDashes) {
  const TopologicalMap one = DriftMap(6), two = TwoSessionDriftMap(6, 3);
  const PlanResult plan = HopPlan(one, 1);  // nodes 0 2 3 5 7 9 11: frames 0 1 1 2 3 4 5
  const PlanResult crossing = Typed(two, plan);
  ASSERT_EQ(crossing.edges[3].type, EdgeType::kCrossSession);  // node 5 (frame 2, day) -> 7 (frame 3, night)
  const auto images = Images(one, plan);
  const cv::Mat a = DrawPlan(one, plan, images), b = DrawPlan(two, crossing, images);
  ASSERT_EQ(a.size(), b.size());
  if (std::getenv("ROBOHOP_VIS_DEMO_DIR"))
    WriteImage(std::string(std::getenv("ROBOHOP_VIS_DEMO_DIR")) + "/vis_test_cross_session.png", b);
  auto panel = [](const cv::Mat& m, int k) {  // 6 panels: 4 columns, 2 rows
    return m(cv::Rect((k % 4) * (160 + kPlanPanelGap), (k / 4) * (120 + kPlanPanelGap), 160, 120));
  };
  auto magenta = [](const cv::Mat& m, cv::Rect r) {
    r &= cv::Rect(0, 0, m.cols, m.rows);
    int n = 0;
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x) n += m.at<cv::Vec3b>(y, x) == cv::Vec3b(255, 0, 255);
    return n;
  };
  const cv::Rect all(0, 0, 160, 120);
  EXPECT_EQ(magenta(a, cv::Rect(0, 0, a.cols, a.rows)), 0);
  // Frame 3's panel, reached from day: its left border in dashes, between the captions.
  const cv::Rect left(0, 30, 2, 60);
  EXPECT_GT(magenta(panel(b, 3), left), 10);
  EXPECT_LT(magenta(panel(b, 3), left), left.area()) << "not dashed";
  // Both ends of the step: a dashed box around the disc (node 5 in frame 2, node 7 in frame 3).
  for (const auto& [k, node] : {std::pair{2, 5}, std::pair{3, 7}}) {
    const BoundingBox& box = two.segments[static_cast<std::size_t>(node)].bbox;
    const cv::Rect ring(box.x - 6, box.y - 6, box.width + 12, box.height + 12);
    const cv::Rect inner(box.x + 2, box.y + 2, box.width - 4, box.height - 4);
    EXPECT_GT(magenta(panel(b, k), ring) - magenta(panel(b, k), inner), 20) << "panel " << k;
  }
  EXPECT_EQ(magenta(panel(b, 2), left), 0) << "frame 2 is not reached from another session";
  // Panel 0: the legend entry; panels of neither end: nothing.
  EXPECT_GT(magenta(panel(b, 0), all), 20);
  for (int k : {1, 4, 5}) EXPECT_EQ(magenta(panel(b, k), all), 0) << "panel " << k;
}

TEST(DrawPlan, RejectsBadInputAndDrawsMissingPlans) {
  const TopologicalMap map = DriftMap(3);
  const PlanResult plan = HopPlan(map, 1);
  EXPECT_THROW(DrawPlan(map, plan, std::vector<cv::Mat>(2)), Error);
  EXPECT_THROW(DrawPlan(map, plan, Images(map, plan), 0), Error);
  PlanResult bad = plan;
  bad.nodes[1] = NodeId(1000);
  EXPECT_THROW(DrawPlan(map, bad, Images(map, plan)), Error);
  const cv::Mat none = DrawPlan(map, PlanResult{}, {});
  EXPECT_EQ(none.size(), cv::Size(160, 120));
}

}  // namespace
}  // namespace robohop
