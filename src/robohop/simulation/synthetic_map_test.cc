#include "robohop/simulation/synthetic_map.h"

#include <gtest/gtest.h>

#include "robohop/core/error.h"

namespace robohop {
namespace {

TEST(SyntheticMap, SizesAndValidity) {
  SyntheticMapOptions o;
  o.frames = 20;
  o.nodes_per_frame = 30;
  o.descriptor_dim = 16;
  const TopologicalMap map = MakeSyntheticMap(o);
  EXPECT_EQ(map.NumFrames(), 20u);
  EXPECT_EQ(map.NumNodes(), 600u);
  EXPECT_EQ(map.descriptors.cols(), 16);
  EXPECT_NO_THROW(map.Validate());
  EXPECT_GT(map.CountEdges(EdgeType::kIntra), 600u);
  // Persistent tracks give inter edges between most consecutive frames.
  EXPECT_GT(map.CountEdges(EdgeType::kInter), 19u * 10);
  for (Eigen::Index i = 0; i < map.descriptors.rows(); ++i)
    EXPECT_NEAR(map.descriptors.row(i).norm(), 1.f, 1e-4);
}

TEST(SyntheticMap, DeterministicPerSeed) {
  SyntheticMapOptions o;
  o.frames = 5;
  o.nodes_per_frame = 10;
  o.descriptor_dim = 8;
  const TopologicalMap a = MakeSyntheticMap(o), b = MakeSyntheticMap(o);
  EXPECT_TRUE(a.descriptors == b.descriptors);
  o.seed = 2;
  EXPECT_FALSE(MakeSyntheticMap(o).descriptors == a.descriptors);
}

TEST(SyntheticMap, InvalidOptions) {
  SyntheticMapOptions o;
  o.persistence = 2.f;
  EXPECT_THROW(MakeSyntheticMap(o), Error);
}

}  // namespace
}  // namespace robohop
