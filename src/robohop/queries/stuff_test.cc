#include "robohop/queries/stuff.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/queries/fake_text_encoder.h"

namespace robohop {
namespace {

const std::vector<std::vector<float>> kRows{
    {0.9f, 0.1f, 0.1f},   // floor
    {0.1f, 0.2f, 0.9f},   // object
    {0.1f, 0.8f, 0.3f},   // wall
    {0.3f, 0.3f, 0.31f},  // object, barely
};

TEST(FlagStuff, MatrixExactFlags) {
  const TopologicalMap map = testing::MapWithClip({4}, kRows);
  Matrix labels(3, 3);
  labels << 2, 0, 0,  // floor (norm does not matter)
      0, 1, 0,        // wall
      0, 0, 1;        // object
  EXPECT_EQ(FlagStuff(*map.clip, labels, 2), (std::vector<bool>{true, false, true, false}));
  EXPECT_EQ(FlagStuff(*map.clip, labels, 0), (std::vector<bool>{false, false, false, false}));
  EXPECT_EQ(FlagStuff(*map.clip, labels, 3), (std::vector<bool>{true, true, true, true}));
  EXPECT_THROW(FlagStuff(*map.clip, labels, 4), Error);
  EXPECT_THROW(FlagStuff(*map.clip, labels, -1), Error);
  EXPECT_THROW(FlagStuff(*map.clip, Matrix(0, 3), 0), Error);
  EXPECT_THROW(FlagStuff(*map.clip, Matrix::Ones(2, 4), 1), Error);
}

TEST(FlagStuff, WithEncoderAndOptions) {
  const TopologicalMap map = testing::MapWithClip({2, 2}, kRows);
  testing::FakeTextEncoder enc(3);
  enc.Add("floor", {1, 0, 0});
  enc.Add("wall", {0, 1, 0});
  enc.Add("object", {0, 0, 1});
  StuffOptions opt;
  opt.labels = {"floor", "wall"};
  EXPECT_EQ(FlagStuff(map, enc, opt), (std::vector<bool>{true, false, true, false}));
  ASSERT_EQ(enc.calls.size(), 1u);
  EXPECT_EQ(enc.calls[0], (std::vector<std::string>{"floor", "wall", "object"}));

  testing::FakeTextEncoder wrong_dim(4);
  EXPECT_THROW(FlagStuff(map, wrong_dim, opt), Error);
  StuffOptions bad;
  bad.thing_labels.clear();
  std::string err;
  EXPECT_FALSE(bad.IsValid(&err));
  EXPECT_NE(err.find("thing_labels"), std::string::npos);
  EXPECT_THROW(FlagStuff(map, enc, bad), Error);
  bad = StuffOptions{};
  bad.labels = {"floor", ""};
  EXPECT_FALSE(bad.IsValid(&err));
  EXPECT_NE(err.find("labels"), std::string::npos);
  EXPECT_TRUE(StuffOptions{}.IsValid(&err));
  TopologicalMap no_clip = map;
  no_clip.clip.reset();
  EXPECT_THROW(FlagStuff(no_clip, enc, opt), Error);
}

// frame 0: nodes 0 1 2, frame 1: nodes 3 4.
TopologicalMap FiveNodes() {
  std::vector<std::vector<float>> clip;
  for (int i = 0; i < 5; ++i) clip.push_back({static_cast<float>(i), 1.f});
  TopologicalMap map = testing::MapWithClip({3, 2}, clip);
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra),
               MakeEdge(NodeId(1), NodeId(2), EdgeType::kIntra),
               MakeEdge(NodeId(0), NodeId(2), EdgeType::kIntra),
               MakeEdge(NodeId(2), NodeId(3), EdgeType::kInter, 0.9f),
               MakeEdge(NodeId(3), NodeId(4), EdgeType::kIntra),
               MakeEdge(NodeId(1), NodeId(4), EdgeType::kInter, 0.8f)};
  map.descriptor_name = "test";
  map.Validate();
  return map;
}

TEST(RemoveNodes, RenumbersConsistently) {
  const TopologicalMap map = FiveNodes();
  const TopologicalMap out = RemoveNodes(map, {false, true, false, false, false});
  EXPECT_NO_THROW(out.Validate());
  ASSERT_EQ(out.NumNodes(), 4u);
  EXPECT_EQ(out.NumFrames(), 2u);
  EXPECT_EQ(out.descriptor_name, "test");
  const std::vector<std::uint32_t> old_of{0, 2, 3, 4};
  const std::vector<std::uint32_t> frame_of{0, 0, 1, 1};
  const std::vector<std::uint32_t> index_of{0, 1, 0, 1};
  for (std::uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(out.nodes[i].id.value, i);
    EXPECT_EQ(out.nodes[i].frame.value, frame_of[i]);
    EXPECT_EQ(out.nodes[i].segment_index, index_of[i]);
    EXPECT_EQ(out.nodes[i].x, map.nodes[old_of[i]].x);
    EXPECT_EQ(out.segments[i].area, 100 + static_cast<std::int64_t>(old_of[i]));
    EXPECT_EQ(out.descriptors(i, 0), static_cast<float>(old_of[i]));
    EXPECT_EQ((*out.clip)(i, 0), static_cast<float>(old_of[i]));
  }
  ASSERT_EQ(out.edges.size(), 3u);
  EXPECT_EQ(out.edges[0].source.value, 0u);
  EXPECT_EQ(out.edges[0].target.value, 1u);
  EXPECT_EQ(out.edges[0].type, EdgeType::kIntra);
  EXPECT_EQ(out.edges[1].source.value, 1u);
  EXPECT_EQ(out.edges[1].target.value, 2u);
  EXPECT_EQ(out.edges[1].type, EdgeType::kInter);
  EXPECT_FLOAT_EQ(out.edges[1].similarity, 0.9f);
  EXPECT_EQ(out.edges[2].source.value, 2u);
  EXPECT_EQ(out.edges[2].target.value, 3u);
  EXPECT_EQ(out.CountEdges(EdgeType::kIntra), 2u);
  EXPECT_EQ(out.CountEdges(EdgeType::kInter), 1u);
}

TEST(RemoveNodes, KeepsFrameLeftEmptyAndHandlesNoClip) {
  TopologicalMap map = FiveNodes();
  map.clip.reset();
  const TopologicalMap out = RemoveNodes(map, {false, false, false, true, true});
  EXPECT_NO_THROW(out.Validate());
  EXPECT_EQ(out.NumFrames(), 2u);
  EXPECT_EQ(out.NumNodes(), 3u);
  EXPECT_FALSE(out.clip.has_value());
  EXPECT_EQ(out.edges.size(), 3u);
  const auto [lo, hi] = out.FrameNodes(FrameId(1));
  EXPECT_EQ(lo, hi);
  const TopologicalMap none = RemoveNodes(map, std::vector<bool>(5, true));
  EXPECT_NO_THROW(none.Validate());
  EXPECT_EQ(none.NumNodes(), 0u);
  EXPECT_TRUE(none.edges.empty());
  EXPECT_EQ(RemoveNodes(map, std::vector<bool>(5, false)).edges.size(), map.edges.size());
  EXPECT_THROW(RemoveNodes(map, {true}), Error);
}

// Issue 26: the sessions and stale marks of a multi-session map are kept
// (the marks renumbered with their nodes), so the result validates.
TEST(RemoveNodes, KeepsSessionsAndRenumbersStaleMarks) {
  TopologicalMap map = FiveNodes();
  map.frames[1].session = 1;
  for (Edge& e : map.edges)
    if (e.type == EdgeType::kInter) e.type = EdgeType::kCrossSession;
  map.sessions = {Session{.id = NewSessionId(), .name = "a"}, Session{.id = NewSessionId(), .name = "b"}};
  map.stale_nodes = {StaleNode{NodeId(1), 0, 1}, StaleNode{NodeId(2), 0, 1}};
  ASSERT_NO_THROW(map.Validate());
  const TopologicalMap out = RemoveNodes(map, {false, true, false, false, false});
  EXPECT_NO_THROW(out.Validate());
  ASSERT_EQ(out.sessions.size(), 2u);
  EXPECT_EQ(out.sessions[1].id, map.sessions[1].id);
  EXPECT_EQ(out.frames[1].session, 1u);
  ASSERT_EQ(out.stale_nodes.size(), 1u);
  EXPECT_EQ(out.stale_nodes[0].node, NodeId(1));  // old node 2
}

TEST(RemoveNodes, StuffPipeline) {
  const TopologicalMap map = testing::MapWithClip({4}, kRows);
  testing::FakeTextEncoder enc(3);
  enc.Add("floor", {1, 0, 0});
  enc.Add("ceiling", {-1, 0, 0});
  enc.Add("wall", {0, 1, 0});
  enc.Add("object", {0, 0, 1});
  const TopologicalMap things = RemoveNodes(map, FlagStuff(map, enc));
  ASSERT_EQ(things.NumNodes(), 2u);
  EXPECT_FLOAT_EQ((*things.clip)(0, 2), 0.9f);
  EXPECT_FLOAT_EQ((*things.clip)(1, 2), 0.31f);
}

}  // namespace
}  // namespace robohop
