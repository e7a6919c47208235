#include "robohop/core/map.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"

namespace robohop {
namespace {

TopologicalMap TwoFrameMap() {
  TopologicalMap map;
  for (int f = 0; f < 2; ++f) map.frames.push_back({FrameId(f), "", 8, 8});
  for (int i = 0; i < 4; ++i) {
    map.nodes.push_back({NodeId(i), FrameId(i / 2), std::uint32_t(i % 2), 1.f, 1.f});
    map.segments.push_back(Segment{});
  }
  map.descriptors = Matrix::Identity(4, 4);
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra),
               MakeEdge(NodeId(1), NodeId(3), EdgeType::kInter, 0.8f)};
  return map;
}

TEST(Map, ValidMapPasses) {
  const TopologicalMap map = TwoFrameMap();
  EXPECT_NO_THROW(map.Validate());
  EXPECT_EQ(map.CountEdges(EdgeType::kIntra), 1u);
  EXPECT_EQ(map.CountEdges(EdgeType::kInter), 1u);
  const auto [lo, hi] = map.FrameNodes(FrameId(1));
  EXPECT_EQ(lo, NodeId(2));
  EXPECT_EQ(hi, NodeId(4));
}

TEST(Map, EdgeTypeMustMatchFrames) {
  TopologicalMap map = TwoFrameMap();
  map.edges.push_back(MakeEdge(NodeId(0), NodeId(2), EdgeType::kIntra));
  EXPECT_THROW(map.Validate(), Error);
}

TEST(Map, DescriptorRowsMustMatchNodes) {
  TopologicalMap map = TwoFrameMap();
  map.descriptors = Matrix::Zero(3, 4);
  EXPECT_THROW(map.Validate(), Error);
}


// Three frames: frames 0, 1 in session 0 (nodes 0-3), frame 2 in session 1 (nodes 4, 5).
TopologicalMap TwoSessionMap() {
  TopologicalMap map = TwoFrameMap();
  map.frames.push_back({FrameId(2), "", 8, 8, 1});
  for (int i = 4; i < 6; ++i) {
    map.nodes.push_back({NodeId(i), FrameId(2), std::uint32_t(i - 4), 1.f, 1.f});
    map.segments.push_back(Segment{});
  }
  map.descriptors = Matrix::Identity(6, 6);
  map.sessions = {Session{.id = "0123456789abcdef0123456789abcdef", .name = "day"},
                  Session{.id = NewSessionId(), .name = "night"}};
  map.edges.push_back(MakeEdge(NodeId(5), NodeId(3), EdgeType::kCrossSession, 0.9f, 12));
  return map;
}

TEST(MapSessions, KeysCountWithinTheSessionAndMapBack) {
  const TopologicalMap map = TwoSessionMap();
  EXPECT_NO_THROW(map.Validate());
  EXPECT_EQ(map.NumSessions(), 2u);
  EXPECT_EQ(map.SessionFrames(1), std::make_pair(FrameId(2), FrameId(3)));
  EXPECT_EQ(map.SessionNodes(0), std::make_pair(NodeId(0), NodeId(4)));
  EXPECT_EQ(map.KeyOf(NodeId(3)), (NodeKey{0, 3}));
  EXPECT_EQ(map.KeyOf(NodeId(5)), (NodeKey{1, 1}));
  for (std::uint32_t n = 0; n < 6; ++n) EXPECT_EQ(map.NodeOf(map.KeyOf(NodeId(n))), NodeId(n));
  EXPECT_FALSE(map.NodeOf(NodeKey{1, 2}).has_value());
  EXPECT_FALSE(map.NodeOf(NodeKey{2, 0}).has_value());
  EXPECT_EQ(map.SessionId(0), "0123456789abcdef0123456789abcdef");
  EXPECT_EQ(map.edges.back().inliers, 12u);
  EXPECT_STREQ(EdgeTypeName(EdgeType::kCrossSession), "cross-session");
}

TEST(MapSessions, AMapWithoutSessionRecordsIsOneImplicitSession) {
  const TopologicalMap map = TwoFrameMap();
  EXPECT_EQ(map.NumSessions(), 1u);
  EXPECT_EQ(map.KeyOf(NodeId(2)), (NodeKey{0, 2}));
  EXPECT_EQ(map.SessionId(0), "");
}

TEST(MapSessions, EdgeTypesMustAgreeWithSessions) {
  TopologicalMap map = TwoSessionMap();
  map.edges.push_back(MakeEdge(NodeId(0), NodeId(4), EdgeType::kInter, 0.7f));  // inter across sessions
  EXPECT_THROW(map.Validate(), Error);
  map = TwoSessionMap();
  map.edges.push_back(MakeEdge(NodeId(0), NodeId(2), EdgeType::kCrossSession, 0.7f));  // within a session
  EXPECT_THROW(map.Validate(), Error);
}

TEST(MapSessions, SessionsMustBeContiguousWithDistinctIds) {
  TopologicalMap map = TwoSessionMap();
  map.frames[0].session = 1;
  EXPECT_THROW(map.Validate(), Error);
  map = TwoSessionMap();
  map.sessions[1].id = map.sessions[0].id;
  EXPECT_THROW(map.Validate(), Error);
  map = TwoSessionMap();
  map.frames[2].session = 2;
  EXPECT_THROW(map.Validate(), Error);
}

TEST(MapSessions, StaleMarksAreFoundAndChecked) {
  TopologicalMap map = TwoSessionMap();
  map.stale_nodes = {StaleNode{NodeId(1), 0, 1}, StaleNode{NodeId(2), 0, 1}};
  EXPECT_NO_THROW(map.Validate());
  ASSERT_NE(map.StaleMark(NodeId(2)), nullptr);
  EXPECT_EQ(map.StaleMark(NodeId(2))->stale_in_session, 1u);
  EXPECT_EQ(map.StaleMark(NodeId(0)), nullptr);
  std::swap(map.stale_nodes[0], map.stale_nodes[1]);
  EXPECT_THROW(map.Validate(), Error);
}

TEST(MapSessions, NewSessionIdsAre32HexDigitsAndDiffer) {
  const std::string a = NewSessionId(), b = NewSessionId();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace robohop
