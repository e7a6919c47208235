// Planner::DistanceFieldTo: hops equal DistancesTo, track steps equal the
// fewest inter-image edges over fewest-hop paths (checked against a
// Bellman-Ford fixpoint on (hops, steps) pairs), and a track's nodes count
// down towards its hop.
#include <limits>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/testing/test_maps.h"
#include "robohop/planning/planner.h"

namespace robohop {
namespace {

constexpr int kInf = std::numeric_limits<int>::max();

// Relax every edge until nothing changes: lexicographic (hops, steps).
std::vector<std::pair<int, int>> BellmanFord(const TopologicalMap& map, const std::vector<NodeId>& goals) {
  std::vector<std::pair<int, int>> d(map.NumNodes(), {kInf, kInf});
  for (NodeId g : goals) d[g.value] = {0, 0};
  for (bool changed = true; changed;) {
    changed = false;
    for (const Edge& e : map.edges) {
      const bool intra = e.type == EdgeType::kIntra;
      for (auto [a, b] : {std::pair{e.source.value, e.target.value}, std::pair{e.target.value, e.source.value}}) {
        if (d[a].first == kInf) continue;
        const std::pair<int, int> c{d[a].first + (intra ? 1 : 0), d[a].second + (intra ? 0 : 1)};
        if (c < d[b]) d[b] = c, changed = true;
      }
    }
  }
  return d;
}

TEST(DistanceField, MatchesReferenceOnRandomGraphs) {
  std::mt19937 rng(21);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int frames = 1 + static_cast<int>(rng() % 6);
    std::vector<int> sizes(frames);
    for (int& s : sizes) s = 1 + static_cast<int>(rng() % 5);
    TopologicalMap map = testing::RandomMap(sizes, 0, static_cast<std::uint32_t>(rng()));
    const std::uint32_t n = static_cast<std::uint32_t>(map.NumNodes());
    for (std::uint32_t k = 0, m = rng() % (2 * n + 1); k < m; ++k) {
      const std::uint32_t a = rng() % n, b = rng() % n;
      if (a == b) continue;
      const bool same = map.nodes[a].frame == map.nodes[b].frame;
      map.edges.push_back(MakeEdge(NodeId(a), NodeId(b), same ? EdgeType::kIntra : EdgeType::kInter));
    }
    const Planner planner(map, PlanMode::kIntraDt);
    const std::vector<NodeId> goals = {NodeId(rng() % n), NodeId(rng() % n)};
    const Planner::DistanceField field = planner.DistanceFieldTo(goals);
    EXPECT_EQ(field.hops, planner.DistancesTo(goals));
    const auto ref = BellmanFord(map, goals);
    for (std::uint32_t i = 0; i < n; ++i) {
      const int hops = ref[i].first == kInf ? Planner::kUnreachable : ref[i].first;
      const int steps = ref[i].second == kInf ? Planner::kUnreachable : ref[i].second;
      EXPECT_EQ(field.hops[i], hops) << "trial " << trial << " node " << i;
      EXPECT_EQ(field.track_steps[i], steps) << "trial " << trial << " node " << i;
      checked += ref[i].second > 0 && ref[i].second != kInf;
    }
    // Intra-All (hubs): the same hops as DistancesTo there.
    const Planner all(map, PlanMode::kIntraAll);
    EXPECT_EQ(all.DistanceFieldTo(goals).hops, all.DistancesTo(goals));
  }
  EXPECT_GT(checked, 100);  // the step part was exercised, not just zeros
}

// One segment tracked over frames 0..3 (nodes 0, 2, 4, 6), hopping in
// frame 3 to node 7, the goal; nodes 1, 3, 5 are side segments.
TEST(DistanceField, TrackStepsCountDownAlongATrack) {
  TopologicalMap map = testing::RandomMap({2, 2, 2, 2}, 0, 3);
  auto add = [&](std::uint32_t a, std::uint32_t b, EdgeType t) {
    map.edges.push_back(MakeEdge(NodeId(a), NodeId(b), t));
  };
  for (std::uint32_t f = 0; f < 3; ++f) add(2 * f, 2 * f + 2, EdgeType::kInter);
  for (std::uint32_t f = 0; f < 4; ++f) add(2 * f, 2 * f + 1, EdgeType::kIntra);
  const Planner planner(map, PlanMode::kIntraDt);
  const Planner::DistanceField field = planner.DistanceFieldTo({NodeId(7)});
  EXPECT_EQ(field.hops, (std::vector<int>{1, 2, 1, 2, 1, 2, 1, 0}));
  // Hops are flat along the track; the steps tell how far along it a node is.
  EXPECT_EQ(field.track_steps[0], 3);
  EXPECT_EQ(field.track_steps[2], 2);
  EXPECT_EQ(field.track_steps[4], 1);
  EXPECT_EQ(field.track_steps[6], 0);
  EXPECT_EQ(field.track_steps[1], 3);  // a side segment: one hop onto the track, then its steps
  EXPECT_EQ(field.track_steps[7], 0);
  EXPECT_THROW(planner.DistanceFieldTo({}), Error);
  EXPECT_THROW(planner.DistanceFieldTo({NodeId(8)}), Error);
}

}  // namespace
}  // namespace robohop
