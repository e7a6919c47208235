#include "robohop/core/types.h"

#include <gtest/gtest.h>

namespace robohop {
namespace {

TEST(Segment, GeometryFromMask) {
  cv::Mat m = cv::Mat::zeros(10, 20, CV_8UC1);
  m(cv::Rect(4, 2, 6, 3)).setTo(255);  // x 4..9, y 2..4
  const Segment s = MakeSegment(EncodeMask(m));
  EXPECT_EQ(s.area, 18);
  EXPECT_EQ(s.bbox, (BoundingBox{4, 2, 6, 3}));
  EXPECT_FLOAT_EQ(s.centroid_x, 6.5f);
  EXPECT_FLOAT_EQ(s.centroid_y, 3.0f);
}

TEST(Segment, RunsSpanningColumns) {
  cv::Mat m = cv::Mat::zeros(3, 3, CV_8UC1);
  m.at<std::uint8_t>(2, 0) = 1;  // bottom of column 0
  m.at<std::uint8_t>(0, 1) = 1;  // top of column 1: one run across columns
  const Segment s = MakeSegment(EncodeMask(m));
  EXPECT_EQ(s.area, 2);
  EXPECT_FLOAT_EQ(s.centroid_x, 0.5f);
  EXPECT_FLOAT_EQ(s.centroid_y, 1.0f);
  EXPECT_EQ(s.bbox, (BoundingBox{0, 0, 2, 3}));
}

TEST(Edge, CanonicalOrder) {
  const Edge e = MakeEdge(NodeId(5), NodeId(2), EdgeType::kInter, 0.9f);
  EXPECT_EQ(e.source, NodeId(2));
  EXPECT_EQ(e.target, NodeId(5));
  EXPECT_STREQ(EdgeTypeName(e.type), "inter");
}

TEST(StrongId, DefaultIsInvalid) {
  EXPECT_FALSE(NodeId().valid());
  EXPECT_TRUE(NodeId(0).valid());
  EXPECT_LT(FrameId(1), FrameId(2));
}

}  // namespace
}  // namespace robohop
