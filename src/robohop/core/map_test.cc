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

}  // namespace
}  // namespace robohop
