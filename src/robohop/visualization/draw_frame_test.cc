#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/visualization/draw.h"
#include "robohop/visualization/draw_style.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

using testing::AddDisc;
using testing::AddFrame;
using testing::AddRect;
using testing::FinishMap;
using testing::GradientImage;

int Diff(const cv::Mat& a, const cv::Mat& b, int x, int y) {
  const cv::Vec3b p = a.at<cv::Vec3b>(y, x), q = b.at<cv::Vec3b>(y, x);
  return std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]);
}

// Frame 0 (200x150): rectangle A and disc B joined by an intra edge.
// Frame 1 (`size1`): A' and B', matched to A (similarity 0.9) and B (0.3).
TopologicalMap TwoFrameMap(cv::Size size1 = {240, 150}, bool intra = true) {
  TopologicalMap map;
  AddFrame(map, {200, 150});
  const NodeId a = AddRect(map, {20, 40, 50, 60});
  const NodeId b = AddDisc(map, {150, 90}, 25);
  AddFrame(map, size1);
  const NodeId a1 = AddRect(map, {30, 45, 50, 60});
  const NodeId b1 = AddDisc(map, {170, 95}, 25);
  if (intra) map.edges.push_back(MakeEdge(a, b, EdgeType::kIntra));
  map.edges.push_back(MakeEdge(a, a1, EdgeType::kInter, 0.9f));
  map.edges.push_back(MakeEdge(b, b1, EdgeType::kInter, 0.3f));
  FinishMap(map);
  return map;
}

TEST(DrawFrame, ChangesSegmentPixelsAndLeavesFarPixelsAlone) {
  const TopologicalMap map = TwoFrameMap();
  const cv::Mat image = GradientImage({200, 150});
  const cv::Mat out = DrawFrame(map, FrameId(0), image);
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.size(), cv::Size(200, 150));
  EXPECT_GT(Diff(out, image, 28, 92), 30);   // inside A, off its centroid and edge
  EXPECT_GT(Diff(out, image, 150, 108), 30);  // inside B
  EXPECT_EQ(Diff(out, image, 100, 140), 0);  // background, far from everything
  EXPECT_EQ(Diff(out, image, 190, 60), 0);
}

TEST(DrawFrame, DrawsTheFramesIntraEdgesAsLinesBetweenCentroids) {
  const TopologicalMap with = TwoFrameMap(), without = TwoFrameMap({240, 150}, false);
  const cv::Mat image = GradientImage({200, 150});
  const cv::Mat a = DrawFrame(with, FrameId(0), image), b = DrawFrame(without, FrameId(0), image);
  const cv::Point2f p(with.nodes[0].x, with.nodes[0].y), q(with.nodes[1].x, with.nodes[1].y);
  int near_line = 0, elsewhere = 0;
  for (int y = 50; y < 150; ++y) {  // below the caption, whose text differs
    for (int x = 0; x < 200; ++x) {
      if (Diff(a, b, x, y) == 0) continue;
      const cv::Point2f v = q - p, w = cv::Point2f(x, y) - p;
      const float t = std::clamp(w.dot(v) / v.dot(v), 0.f, 1.f);
      const cv::Point2f d = w - t * v;
      (std::hypot(d.x, d.y) <= 4.0 ? near_line : elsewhere)++;
    }
  }
  EXPECT_EQ(elsewhere, 0);
  EXPECT_GT(near_line, static_cast<int>(std::hypot(q.x - p.x, q.y - p.y)));
}

TEST(DrawFrame, AcceptsEmptyGrayAndResizedImages) {
  const TopologicalMap map = TwoFrameMap();
  const cv::Mat from_empty = DrawFrame(map, FrameId(0), cv::Mat());
  ASSERT_EQ(from_empty.size(), cv::Size(200, 150));
  EXPECT_EQ(from_empty.at<cv::Vec3b>(140, 100), cv::Vec3b(128, 128, 128));
  const cv::Mat gray(150, 200, CV_8UC1, cv::Scalar(77));
  const cv::Mat from_gray = DrawFrame(map, FrameId(0), gray);
  EXPECT_EQ(from_gray.type(), CV_8UC3);
  EXPECT_EQ(from_gray.at<cv::Vec3b>(140, 100), cv::Vec3b(77, 77, 77));
  const cv::Mat small(75, 100, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat from_small = DrawFrame(map, FrameId(0), small);
  ASSERT_EQ(from_small.size(), cv::Size(200, 150));
  EXPECT_EQ(from_small.at<cv::Vec3b>(140, 100), cv::Vec3b(10, 20, 30));
}

TEST(DrawFrame, ThrowsOnFrameOutsideTheMap) {
  const TopologicalMap map = TwoFrameMap();
  EXPECT_THROW(DrawFrame(map, FrameId(2), cv::Mat()), Error);
  EXPECT_THROW(DrawFrame(map, FrameId(), cv::Mat()), Error);
  EXPECT_THROW(DrawMatches(map, FrameId(0), cv::Mat(), FrameId(5), cv::Mat()), Error);
}

TEST(DrawMatches, PutsFramesSideBySide) {
  const TopologicalMap map = TwoFrameMap({240, 180});
  const cv::Mat out = DrawMatches(map, FrameId(0), GradientImage({200, 150}), FrameId(1),
                                  GradientImage({240, 180}));
  EXPECT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.cols, 200 + 240);
  EXPECT_EQ(out.rows, 180);
}

TEST(DrawMatches, ColoursLinesFromRedToGreenBySimilarity) {
  const TopologicalMap map = TwoFrameMap();
  const cv::Mat left = GradientImage({200, 150}), right = GradientImage({240, 150});
  const cv::Mat out = DrawMatches(map, FrameId(0), left, FrameId(1), right);
  auto midpoint = [&](int n0, int n1) {
    const float x = 0.5f * (map.nodes[n0].x + map.nodes[n1].x + 200.f);
    const float y = 0.5f * (map.nodes[n0].y + map.nodes[n1].y);
    return out.at<cv::Vec3b>(static_cast<int>(std::lround(y)), static_cast<int>(std::lround(x)));
  };
  const cv::Vec3b strong = midpoint(0, 2), weak = midpoint(1, 3);  // BGR
  EXPECT_GT(strong[1], strong[2] + 60) << strong;  // green
  EXPECT_GT(weak[2], weak[1] + 60) << weak;        // red
  // Far from segments, lines and captions the images are untouched.
  EXPECT_EQ(Diff(out(cv::Rect(0, 0, 200, 150)), left, 190, 20 + 40), 0);
  EXPECT_EQ(Diff(out(cv::Rect(200, 0, 240, 150)), right, 225, 30), 0);
}

TEST(DrawMatches, DrawsTheLinksBetweenFramesOfTwoSessions) {
  TopologicalMap map = TwoFrameMap();
  map.sessions = {Session{.id = NewSessionId(), .name = "day"}, Session{.id = NewSessionId(), .name = "night"}};
  map.frames[1].session = 1;
  for (Edge& e : map.edges)
    if (e.type == EdgeType::kInter) e.type = EdgeType::kCrossSession;
  ASSERT_NO_THROW(map.Validate());
  ASSERT_GT(map.CountEdges(EdgeType::kCrossSession), 0u);
  const cv::Mat out = DrawMatches(map, FrameId(0), GradientImage({200, 150}), FrameId(1), GradientImage({240, 150}));
  const float x = 0.5f * (map.nodes[0].x + map.nodes[2].x + 200.f), y = 0.5f * (map.nodes[0].y + map.nodes[2].y);
  const cv::Vec3b strong = out.at<cv::Vec3b>(static_cast<int>(std::lround(y)), static_cast<int>(std::lround(x)));
  EXPECT_GT(strong[1], strong[2] + 60) << strong;  // the green line of the strong link
}

// The caption counts the links by kind: cross-session links were counted
// as "inter edges".
TEST(DrawMatches, CaptionCountsEachKindOfLinkByName) {
  EXPECT_EQ(vis::LinkCountText(0, 0), "0 inter edges");
  EXPECT_EQ(vis::LinkCountText(1, 0), "1 inter edge");
  EXPECT_EQ(vis::LinkCountText(0, 2), "2 cross-session edges");
  EXPECT_EQ(vis::LinkCountText(3, 1), "3 inter edges, 1 cross-session edge");
  const TopologicalMap one = TwoFrameMap();
  TopologicalMap two = one;
  two.sessions = {Session{.id = NewSessionId(), .name = "day"}, Session{.id = NewSessionId(), .name = "night"}};
  two.frames[1].session = 1;
  for (Edge& e : two.edges)
    if (e.type == EdgeType::kInter) e.type = EdgeType::kCrossSession;
  ASSERT_NO_THROW(two.Validate());
  const cv::Mat left = GradientImage({200, 150}), right = GradientImage({240, 150});
  const cv::Mat a = DrawMatches(one, FrameId(0), left, FrameId(1), right);
  const cv::Mat b = DrawMatches(two, FrameId(0), left, FrameId(1), right);
  // The same links, similarities and lines: only the bottom caption's words differ.
  int above = 0, strip = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) (y < a.rows - 30 ? above : strip) += Diff(a, b, x, y) > 0;
  EXPECT_EQ(above, 0);
  EXPECT_GT(strip, 50) << "the caption says inter edges for cross-session links";
}

TEST(DrawMatches, FramesWithoutMatchesStillDraw) {
  TopologicalMap map = TwoFrameMap();
  map.edges.clear();
  const cv::Mat out = DrawMatches(map, FrameId(0), cv::Mat(), FrameId(0), cv::Mat());
  EXPECT_EQ(out.size(), cv::Size(400, 150));
}

}  // namespace
}  // namespace robohop
