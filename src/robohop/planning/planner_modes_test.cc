// The three plan modes: Intra-All against a materialized complete intra
// subgraph, DA-All against thresholded edges, and a hand-built map where
// the modes differ.
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"
#include "robohop/testing/test_maps.h"
#include "robohop/planning/planner.h"

namespace robohop {
namespace {

// Random map with Delaunay intra edges and sparse random inter edges.
TopologicalMap RandomSparseMap(std::mt19937& rng) {
  const int frames = 1 + static_cast<int>(rng() % 6);
  std::vector<int> sizes(frames);
  for (int& s : sizes) s = static_cast<int>(rng() % 7);
  TopologicalMap map = testing::RandomMap(sizes, 8, static_cast<std::uint32_t>(rng()));
  map.edges = BuildIntraEdges(map, IntraMode::kDelaunay);
  const auto n = static_cast<std::uint32_t>(map.NumNodes());
  for (std::uint32_t k = 0; n > 0 && k < n / 2; ++k) {
    const std::uint32_t a = rng() % n, b = rng() % n;
    if (map.nodes[a].frame != map.nodes[b].frame)
      map.edges.push_back(MakeEdge(NodeId(a), NodeId(b), EdgeType::kInter));
  }
  return map;
}

TEST(PlannerModes, IntraAllEqualsMaterializedCompleteSubgraph) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 80; ++trial) {
    const TopologicalMap map = RandomSparseMap(rng);
    if (map.NumNodes() == 0) continue;
    TopologicalMap full = map;
    full.edges = BuildIntraEdges(map, IntraMode::kComplete);
    for (const Edge& e : map.edges)
      if (e.type == EdgeType::kInter) full.edges.push_back(e);
    const Planner hubs(map, PlanMode::kIntraAll), explicit_graph(full, PlanMode::kIntraDt);
    for (int q = 0; q < 3; ++q) {
      std::vector<NodeId> a, b;
      for (int k = 0; k < 2; ++k) {
        a.push_back(NodeId(static_cast<std::uint32_t>(rng() % map.NumNodes())));
        b.push_back(NodeId(static_cast<std::uint32_t>(rng() % map.NumNodes())));
      }
      EXPECT_EQ(hubs.DistancesTo(b), explicit_graph.DistancesTo(b));
      const PlanResult r = hubs.Plan(a, b), ref = explicit_graph.Plan(a, b);
      ASSERT_EQ(r.status, ref.status);
      if (r.status != PlanResult::Status::kFound) continue;
      EXPECT_EQ(r.cost, ref.cost);
      // Every step is a one-hop jump within a frame or a stored inter edge.
      std::set<std::pair<std::uint32_t, std::uint32_t>> inter;
      for (const Edge& e : map.edges)
        if (e.type == EdgeType::kInter) inter.insert({e.source.value, e.target.value});
      int cost = 0;
      for (std::size_t k = 0; k < r.edges.size(); ++k) {
        const std::uint32_t u = r.nodes[k].value, v = r.nodes[k + 1].value;
        ASSERT_NE(u, v);
        if (r.edges[k].type == EdgeType::kIntra) {
          EXPECT_EQ(map.nodes[u].frame, map.nodes[v].frame);
          EXPECT_EQ(r.edges[k].weight, 1);
        } else {
          EXPECT_TRUE(inter.count({std::min(u, v), std::max(u, v)}));
          EXPECT_EQ(r.edges[k].weight, 0);
        }
        cost += r.edges[k].weight;
      }
      EXPECT_EQ(cost, r.cost);
    }
  }
}

TEST(PlannerModes, IntraAllDistancesFollowHubDirection) {
  // DistancesTo searches the reversed graph (hub -> node costs 1 there):
  // it must agree with forward plans from every node.
  std::mt19937 rng(23);
  for (int trial = 0; trial < 40; ++trial) {
    const TopologicalMap map = RandomSparseMap(rng);
    if (map.NumNodes() == 0) continue;
    const Planner planner(map, PlanMode::kIntraAll);
    const std::vector<NodeId> goals = {NodeId(static_cast<std::uint32_t>(rng() % map.NumNodes()))};
    const std::vector<int> d = planner.DistancesTo(goals);
    for (std::uint32_t i = 0; i < map.NumNodes(); ++i) {
      const PlanResult r = planner.Plan({NodeId(i)}, goals);
      EXPECT_EQ(d[i], r.status == PlanResult::Status::kFound ? r.cost : Planner::kUnreachable);
    }
  }
}

// Frame 0: A(0) B(1) C(2) D(3) on a line (Delaunay: a chain A-B-C-D);
// frame 1: A'(4) E(5) F(6) G(7) on a line. Descriptors: A ~ A' (similarity 1),
// D ~ G with similarity 0.6 (below theta = 0.9), the rest orthogonal.
TopologicalMap HandMap() {
  TopologicalMap map = testing::RandomMap({4, 4}, 8, 3);
  for (std::uint32_t i = 0; i < 8; ++i) {
    map.nodes[i].x = 100.f * (i % 4);
    map.nodes[i].y = 50.f;
  }
  map.descriptors.setZero();
  map.descriptors(0, 0) = map.descriptors(4, 0) = 1;    // A, A'
  map.descriptors(1, 1) = map.descriptors(5, 2) = 1;    // B, E
  map.descriptors(2, 3) = map.descriptors(6, 4) = 1;    // C, F
  map.descriptors(3, 5) = 1;                            // D
  map.descriptors(7, 5) = 0.6f;                         // G
  map.descriptors(7, 6) = 0.8f;
  map.edges = BuildIntraEdges(map, IntraMode::kDelaunay);
  GraphOptions o;
  o.inter_threshold = 0.9f;
  const auto inter = BuildInterEdges(map, o);
  map.edges.insert(map.edges.end(), inter.begin(), inter.end());
  return map;
}

TEST(PlannerModes, HandBuiltMapShowsTheDifference) {
  const TopologicalMap map = HandMap();
  ASSERT_EQ(map.CountEdges(EdgeType::kIntra), 6u);  // two chains of 3 edges
  ASSERT_EQ(map.CountEdges(EdgeType::kInter), 1u);  // only A-A' passes theta
  const Planner dt(map, PlanMode::kIntraDt), all(map, PlanMode::kIntraAll),
      da(map, PlanMode::kDaAll);
  // Across one image: Intra-DT walks the chain, Intra-All jumps.
  EXPECT_EQ(dt.Plan({NodeId(0)}, {NodeId(3)}).cost, 3);
  EXPECT_EQ(all.Plan({NodeId(0)}, {NodeId(3)}).cost, 1);
  EXPECT_EQ(all.Plan({NodeId(0)}, {NodeId(3)}).nodes.size(), 2u);
  // D -> G: Intra-DT goes D-C-B-A, A', E-F-G (6 hops); Intra-All D-A, A', A'-G
  // (2); DA-All has the unthresholded D -> G edge (free).
  const PlanResult p_dt = dt.Plan({NodeId(3)}, {NodeId(7)});
  const PlanResult p_all = all.Plan({NodeId(3)}, {NodeId(7)});
  const PlanResult p_da = da.Plan({NodeId(3)}, {NodeId(7)});
  EXPECT_EQ(p_dt.cost, 6);
  EXPECT_EQ(p_dt.tracks.size(), 7u);
  EXPECT_EQ(p_all.cost, 2);
  EXPECT_EQ(p_all.nodes, (std::vector<NodeId>{NodeId(3), NodeId(0), NodeId(4), NodeId(7)}));
  ASSERT_EQ(p_all.tracks.size(), 3u);
  EXPECT_EQ(p_all.tracks[1].first_step, 1u);  // the A-A' track
  EXPECT_EQ(p_all.tracks[1].last_step, 2u);
  EXPECT_EQ(p_da.cost, 0);
  EXPECT_EQ(p_da.nodes, (std::vector<NodeId>{NodeId(3), NodeId(7)}));
  ASSERT_EQ(p_da.edges.size(), 1u);
  EXPECT_EQ(p_da.edges[0].type, EdgeType::kInter);
}

TEST(PlannerModes, DaAllReachesEveryLaterFrameForFree) {
  // Every segment has a 0-cost edge to its argmax in the next frame, so a
  // plan never needs an intra hop to reach some node of a later frame.
  std::mt19937 rng(5);
  TopologicalMap map = testing::RandomMap({5, 7, 3, 6, 4, 5}, 16, 77);
  map.edges = BuildIntraEdges(map, IntraMode::kDelaunay);
  const Planner da(map, PlanMode::kDaAll, 2);
  for (std::uint32_t s = 0; s < 5; ++s)
    for (std::uint32_t f = 1; f < map.NumFrames(); ++f)
      EXPECT_EQ(da.Plan({NodeId(s)}, da.NodesOfFrame(FrameId(f))).cost, 0);
}

TEST(PlannerModes, DaAllRejectsBadInput) {
  TopologicalMap map = HandMap();
  EXPECT_THROW(Planner(map, PlanMode::kDaAll, 0), Error);
  map.descriptors.resize(0, 8);
  EXPECT_THROW(Planner(map, PlanMode::kDaAll), Error);
  TopologicalMap graph_only = HandMap();  // as LoadMap(path, {.vectors = false}) gives it
  ASSERT_GT(graph_only.NumNodes(), 0u);
  graph_only.descriptors = Matrix(static_cast<Eigen::Index>(graph_only.NumNodes()), 0);
  EXPECT_THROW(Planner(graph_only, PlanMode::kDaAll, 1), Error);
  EXPECT_NO_THROW(Planner(map, PlanMode::kIntraAll));  // descriptors unused
}

}  // namespace
}  // namespace robohop
