#include "robohop/localization/alignment.h"

#include <gtest/gtest.h>

namespace robohop {
namespace {

TEST(ShiftConsensus, TheLargestAgreeingGroupAndItsMembers) {
  std::vector<std::size_t> agreeing;
  const FrameAlignment a = ShiftConsensus({0.5, -0.9, 0.52, 0.48, 0.1}, 0.05, &agreeing);
  EXPECT_EQ(a.matches, 3);
  EXPECT_NEAR(a.shift, 0.5, 1e-9);
  EXPECT_EQ(agreeing, (std::vector<std::size_t>{0, 2, 3}));
  EXPECT_EQ(ShiftConsensus({}, 0.1, &agreeing).matches, 0);
  EXPECT_TRUE(agreeing.empty());
}

TEST(MutualBestMatches, EachTheOthersBestAboveTheThreshold) {
  Matrix sims(3, 3);
  sims << 0.9f, 0.1f, 0.0f,   // row 0 -> col 0, col 0's best is row 0
      0.8f, 0.2f, 0.0f,       // row 1 -> col 0, but col 0 prefers row 0
      0.0f, 0.0f, 0.4f;       // row 2 -> col 2 below 0.5
  const std::vector<MutualMatch> m = MutualBestMatches(sims, 0.5f);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].row, 0);
  EXPECT_EQ(m[0].col, 0);
  EXPECT_FLOAT_EQ(m[0].similarity, 0.9f);
  ExcludeNodes(sims, /*rows=*/true, 10, nullptr);
  const std::vector<bool> exclude = {false, false, false, false, false, false, false, false, false, false, true};
  ExcludeNodes(sims, /*rows=*/true, 10, &exclude);  // row 0 is node 10
  const std::vector<MutualMatch> without = MutualBestMatches(sims, 0.5f);
  ASSERT_EQ(without.size(), 1u);
  EXPECT_EQ(without[0].row, 1);
}

// Two frames of three nodes; frame 1 shows frame 0's content shifted right
// by 0.25 half widths, except one node whose match lands elsewhere.
TEST(MatchFrameNodes, ShiftsAndTheirConsensus) {
  TopologicalMap map;
  map.frames = {{FrameId(0), "", 80, 40, 0}, {FrameId(1), "", 80, 40, 0}};
  const float xs0[] = {20, 40, 60}, xs1[] = {25, 45, 10};
  for (int f = 0; f < 2; ++f)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t id = static_cast<std::uint32_t>(f * 3 + i);
      map.nodes.push_back({NodeId(id), FrameId(static_cast<std::uint32_t>(f)), static_cast<std::uint32_t>(i),
                           f == 0 ? xs0[i] : xs1[i], 20.f});
    }
  Matrix h = Matrix::Zero(6, 3);
  for (int i = 0; i < 3; ++i) h(i, i) = h(3 + i, i) = 1.f;
  const std::vector<NodePairMatch> m = MatchFrameNodes(map, h, FrameId(0), FrameId(1), 0.9f);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].from, NodeId(0));
  EXPECT_EQ(m[0].to, NodeId(3));
  EXPECT_NEAR(m[0].shift, 0.125, 1e-9);  // 5 px of a 40 px half width
  const FrameAlignment a = AlignFrames(map, h, FrameId(0), FrameId(1), 0.9f, 0.05);
  EXPECT_EQ(a.matches, 2);
  EXPECT_NEAR(a.shift, 0.125, 1e-9);
  EXPECT_EQ(AlignFrames(map, h, FrameId(0), FrameId(5), 0.9f).matches, 0);
}

}  // namespace
}  // namespace robohop
