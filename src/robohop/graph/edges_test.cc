#include "robohop/graph/edges.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

using testing::RandomMap;

TEST(FrameOffsets, RangesPerFrame) {
  const TopologicalMap map = RandomMap({3, 0, 2, 5}, 0, 1);
  EXPECT_EQ(FrameOffsets(map), (std::vector<std::uint32_t>{0, 3, 3, 5, 10}));
  for (std::uint32_t f = 0; f < 4; ++f) {
    const auto [lo, hi] = map.FrameNodes(FrameId(f));
    EXPECT_EQ(FrameOffsets(map)[f], lo.value);
    EXPECT_EQ(FrameOffsets(map)[f + 1], hi.value);
  }
}

TEST(FrameOffsets, RejectsUngroupedNodes) {
  TopologicalMap map = RandomMap({2, 2}, 0, 1);
  std::swap(map.nodes[1].frame, map.nodes[2].frame);
  EXPECT_THROW(FrameOffsets(map), Error);
  map.nodes[1].frame = FrameId(7);
  EXPECT_THROW(FrameOffsets(map), Error);
}

TEST(IntraEdges, CompleteHasAllPairsPerFrame) {
  const TopologicalMap map = RandomMap({4, 0, 1, 6}, 0, 2);
  const auto edges = BuildIntraEdges(map, IntraMode::kComplete);
  EXPECT_EQ(edges.size(), 6u + 0u + 0u + 15u);
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
  for (const Edge& e : edges) {
    EXPECT_EQ(e.type, EdgeType::kIntra);
    EXPECT_LT(e.source, e.target);
    EXPECT_EQ(map.nodes[e.source.value].frame, map.nodes[e.target.value].frame);
    EXPECT_TRUE(seen.insert({e.source.value, e.target.value}).second);
  }
}

TEST(IntraEdges, DelaunayPerFrameWithOffsets) {
  const TopologicalMap map = RandomMap({12, 0, 3, 30, 1}, 0, 3);
  const auto offsets = FrameOffsets(map);
  const auto edges = BuildIntraEdges(map, IntraMode::kDelaunay);
  std::set<std::pair<std::uint32_t, std::uint32_t>> got, expected;
  for (const Edge& e : edges) {
    EXPECT_EQ(e.type, EdgeType::kIntra);
    got.insert({e.source.value, e.target.value});
  }
  for (std::uint32_t f = 0; f < map.NumFrames(); ++f) {
    std::vector<float> xs, ys;
    for (std::uint32_t i = offsets[f]; i < offsets[f + 1]; ++i)
      xs.push_back(map.nodes[i].x), ys.push_back(map.nodes[i].y);
    for (auto [a, b] : DelaunayEdges(xs, ys)) expected.insert({offsets[f] + a, offsets[f] + b});
  }
  EXPECT_EQ(got, expected);
  EXPECT_EQ(got.size(), edges.size());
  EXPECT_TRUE(std::is_sorted(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) {
    return std::pair(a.source, a.target) < std::pair(b.source, b.target);
  }));
}

TEST(IntraEdges, FirstFrameSkipsOldFrames) {
  const TopologicalMap map = RandomMap({5, 6, 7}, 0, 4);
  const auto all = BuildIntraEdges(map, IntraMode::kDelaunay);
  const auto tail = BuildIntraEdges(map, IntraMode::kDelaunay, FrameId(1));
  std::vector<Edge> expected;
  for (const Edge& e : all)
    if (map.nodes[e.source.value].frame.value >= 1) expected.push_back(e);
  ASSERT_EQ(tail.size(), expected.size());
  for (std::size_t i = 0; i < tail.size(); ++i) {
    EXPECT_EQ(tail[i].source, expected[i].source);
    EXPECT_EQ(tail[i].target, expected[i].target);
  }
  EXPECT_TRUE(BuildIntraEdges(map, IntraMode::kDelaunay, FrameId(3)).empty());
  EXPECT_THROW(BuildIntraEdges(map, IntraMode::kDelaunay, FrameId(4)), Error);
}

TEST(IntraEdges, EmptyMap) {
  TopologicalMap map;
  EXPECT_TRUE(BuildIntraEdges(map, IntraMode::kDelaunay).empty());
  EXPECT_TRUE(BuildInterEdges(map, GraphOptions{}).empty());
}

TEST(CanonicalizeEdges, SortsAndMerges) {
  std::vector<Edge> e = {MakeEdge(NodeId(3), NodeId(1), EdgeType::kInter, 0.5f),
                         MakeEdge(NodeId(0), NodeId(2), EdgeType::kIntra),
                         MakeEdge(NodeId(1), NodeId(3), EdgeType::kInter, 0.7f),
                         MakeEdge(NodeId(2), NodeId(0), EdgeType::kIntra)};
  CanonicalizeEdges(&e);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].source, NodeId(0));
  EXPECT_EQ(e[0].target, NodeId(2));
  EXPECT_EQ(e[1].source, NodeId(1));
  EXPECT_EQ(e[1].target, NodeId(3));
  EXPECT_FLOAT_EQ(e[1].similarity, 0.7f);
}

TEST(Edges, BuiltMapValidates) {
  TopologicalMap map = RandomMap({8, 9, 0, 7, 10}, 16, 5);
  map.edges = BuildIntraEdges(map, IntraMode::kDelaunay);
  GraphOptions o;
  o.inter_threshold = 0.3f;
  o.close_loop = true;
  o.inter_window = 2;
  const auto inter = BuildInterEdges(map, o);
  map.edges.insert(map.edges.end(), inter.begin(), inter.end());
  EXPECT_NO_THROW(map.Validate());
  EXPECT_GT(map.CountEdges(EdgeType::kInter), 0u);
}

// Issue 26: window edges (the fallback and loop closing too) stay within a
// session; the map of two sessions validates.
TEST(Edges, WindowEdgesStayWithinASession) {
  TopologicalMap map = RandomMap({8, 9, 7, 10, 6}, 16, 5);
  map.sessions = {Session{.id = NewSessionId(), .name = "a"}, Session{.id = NewSessionId(), .name = "b"}};
  for (std::size_t f = 2; f < map.NumFrames(); ++f) map.frames[f].session = 1;
  map.edges = BuildIntraEdges(map, IntraMode::kDelaunay);
  GraphOptions o;
  o.inter_threshold = -1.f;  // every pair of nodes would link
  o.close_loop = true;
  o.inter_window = 3;
  const auto inter = BuildInterEdges(map, o);
  ASSERT_FALSE(inter.empty());
  for (const Edge& e : inter)
    EXPECT_EQ(map.frames[map.nodes[e.source.value].frame.value].session,
              map.frames[map.nodes[e.target.value].frame.value].session);
  map.edges.insert(map.edges.end(), inter.begin(), inter.end());
  EXPECT_NO_THROW(map.Validate());
}

}  // namespace
}  // namespace robohop
