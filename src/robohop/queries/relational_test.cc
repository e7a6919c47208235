#include "robohop/queries/relational.h"

#include <cmath>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/queries/fake_text_encoder.h"

namespace robohop {
namespace {

using testing::Ids;

TopologicalMap RelMap() { return testing::RelationalMap(); }

Vector V(float x, float y, float z) {
  Vector v(3);
  v << x, y, z;
  return v;
}

TEST(SelectRelational, PicksCloserSecondCandidate) {
  const TopologicalMap map = RelMap();
  const Planner planner(map, PlanMode::kIntraDt);
  const RelationalResult r = SelectRelational(map, planner, V(1, 0, 0), V(0, 1, 0));
  EXPECT_EQ(Ids(r.target_candidates), (std::vector<std::uint32_t>{0, 5, 8}));
  EXPECT_EQ(Ids(r.reference_candidates), (std::vector<std::uint32_t>{6, 7, 8}));
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.target, NodeId(5));
  EXPECT_EQ(r.reference, NodeId(6));
  EXPECT_EQ(r.path_cost, 1);
  EXPECT_EQ(r.path, (std::vector<NodeId>{NodeId(5), NodeId(6)}));
}

TEST(SelectRelational, ExcludedNodesAreNeitherTargetNorReference) {
  const TopologicalMap map = RelMap();
  const Planner planner(map, PlanMode::kIntraDt);
  std::vector<bool> stuff(map.NumNodes(), false);
  stuff[5] = stuff[6] = true;  // the winning pair of the test above
  const RelationalResult r = SelectRelational(map, planner, V(1, 0, 0), V(0, 1, 0), 3, &stuff);
  for (const auto* list : {&r.target_candidates, &r.reference_candidates})
    for (const NodeScore& s : *list) EXPECT_FALSE(stuff[s.node.value]) << s.node.value;
  ASSERT_TRUE(r.found);
  EXPECT_NE(r.target, NodeId(5));
  EXPECT_NE(r.reference, NodeId(6));
  std::vector<bool> wrong_size(3, false);
  EXPECT_THROW(SelectRelational(map, planner, V(1, 0, 0), V(0, 1, 0), 3, &wrong_size), Error);
}

TEST(SelectRelational, OnlyBestCandidateGivesLongPath) {
  const TopologicalMap map = RelMap();
  const Planner planner(map, PlanMode::kIntraDt);
  const RelationalResult r = SelectRelational(map, planner, V(1, 0, 0), V(0, 1, 0), 1);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.target, NodeId(0));
  EXPECT_EQ(r.reference, NodeId(6));
  EXPECT_EQ(r.path_cost, 5);
  EXPECT_EQ(r.path.front(), NodeId(0));
  EXPECT_EQ(r.path.back(), NodeId(6));
}

TEST(SelectRelational, TiesGoToHigherScoringTarget) {
  // Reference 2; targets 1 and 3 are both one intra hop from it.
  TopologicalMap map = RelMap();
  const Planner planner(map, PlanMode::kIntraDt);
  for (const auto& [best, second] : {std::pair{3u, 1u}, std::pair{1u, 3u}}) {
    (*map.clip).setZero();
    (*map.clip).col(2).setOnes();  // scores 0 for both queries
    (*map.clip).row(2) = V(0, 1, 0).transpose();
    (*map.clip).row(8) = V(0, 0.5f, std::sqrt(0.75f)).transpose();  // 2nd reference, isolated
    (*map.clip).row(best) = V(1, 0, 0).transpose();
    (*map.clip).row(second) = V(0.9f, 0, std::sqrt(0.19f)).transpose();
    const RelationalResult r = SelectRelational(map, planner, V(1, 0, 0), V(0, 1, 0), 2);
    ASSERT_TRUE(r.found);
    EXPECT_EQ(Ids(r.target_candidates), (std::vector<std::uint32_t>{best, second}));
    EXPECT_EQ(Ids(r.reference_candidates), (std::vector<std::uint32_t>{2, 8}));
    EXPECT_EQ(r.target, NodeId(best));
    EXPECT_EQ(r.reference, NodeId(2));
    EXPECT_EQ(r.path_cost, 1);
  }
}

TEST(SelectRelational, UnreachableForAllPairs) {
  const TopologicalMap map = RelMap();
  const Planner planner(map, PlanMode::kIntraDt);
  // Targets {0, 5} (frames 0-1), reference {7} (isolated).
  const RelationalResult r = SelectRelational(map, planner, V(1, 0, 0), V(0, 0.8f, 0.6f), 2);
  EXPECT_EQ(Ids(r.target_candidates), (std::vector<std::uint32_t>{0, 5}));
  EXPECT_EQ(r.reference_candidates[0].node, NodeId(7));
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.target.valid());
  EXPECT_FALSE(r.reference.valid());
  EXPECT_TRUE(r.path.empty());
  EXPECT_EQ(r.path_cost, 0);
}

TEST(SelectRelational, NodeIsNeverItsOwnReference) {
  const TopologicalMap map = RelMap();
  const Planner planner(map, PlanMode::kIntraDt);
  // Node 8 is the best for both queries and isolated.
  const RelationalResult r =
      SelectRelational(map, planner, V(0.5f, 0.5f, std::sqrt(0.5f)), V(0.5f, 0.5f, std::sqrt(0.5f)), 1);
  EXPECT_FALSE(r.found);
  EXPECT_THROW(SelectRelational(map, planner, V(1, 0, 0), V(0, 1, 0), 0), Error);
  TopologicalMap no_clip = map;
  no_clip.clip.reset();
  const Planner p2(no_clip, PlanMode::kIntraDt);
  EXPECT_THROW(SelectRelational(no_clip, p2, V(1, 0, 0), V(0, 1, 0)), Error);
}

}  // namespace
}  // namespace robohop
