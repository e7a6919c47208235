// Planner search correctness: 0-1 BFS against a reference Dijkstra, path
// reconstruction, tracks, multi-source, unreachable and bad input.
#include "robohop/planning/planner.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

constexpr int kInf = std::numeric_limits<int>::max();
using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;

// Random frames with random intra pairs and random inter edges (any two
// frames), possibly disconnected.
TopologicalMap RandomGraphMap(std::mt19937& rng) {
  const int frames = 1 + static_cast<int>(rng() % 6);
  std::vector<int> sizes(frames);
  for (int& s : sizes) s = static_cast<int>(rng() % 6);
  TopologicalMap map = testing::RandomMap(sizes, 0, static_cast<std::uint32_t>(rng()));
  const int n = static_cast<int>(map.NumNodes());
  const int m = n == 0 ? 0 : static_cast<int>(rng() % (2 * n + 1));
  for (int k = 0; k < m; ++k) {
    const std::uint32_t a = rng() % n, b = rng() % n;
    if (a == b) continue;
    const bool same = map.nodes[a].frame == map.nodes[b].frame;
    map.edges.push_back(MakeEdge(NodeId(a), NodeId(b), same ? EdgeType::kIntra : EdgeType::kInter));
  }
  return map;
}

// Textbook Dijkstra with a binary heap, from a set of sources.
std::vector<int> Dijkstra(const TopologicalMap& map, const std::vector<NodeId>& sources) {
  const std::size_t n = map.NumNodes();
  std::vector<std::vector<std::pair<std::uint32_t, int>>> adj(n);
  for (const Edge& e : map.edges) {
    const int w = e.type == EdgeType::kIntra ? 1 : 0;
    adj[e.source.value].push_back({e.target.value, w});
    adj[e.target.value].push_back({e.source.value, w});
  }
  std::vector<int> dist(n, kInf);
  using Item = std::pair<int, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (NodeId s : sources) dist[s.value] = 0, heap.push({0, s.value});
  while (!heap.empty()) {
    auto [d, u] = heap.top();
    heap.pop();
    if (d > dist[u]) continue;
    for (auto [v, w] : adj[u])
      if (d + w < dist[v]) dist[v] = d + w, heap.push({d + w, v});
  }
  return dist;
}

std::vector<NodeId> RandomSet(std::mt19937& rng, std::size_t n) {
  std::vector<NodeId> out;
  const int k = 1 + static_cast<int>(rng() % 3);
  for (int i = 0; i < k; ++i) out.push_back(NodeId(static_cast<std::uint32_t>(rng() % n)));
  return out;
}

// Checks the plan's internal consistency against the map's edges.
void ExpectValidPlan(const TopologicalMap& map, const PlanResult& r,
                     const std::vector<NodeId>& sources, const std::vector<NodeId>& targets) {
  ASSERT_EQ(r.status, PlanResult::Status::kFound);
  ASSERT_FALSE(r.nodes.empty());
  EXPECT_NE(std::find(sources.begin(), sources.end(), r.nodes.front()), sources.end());
  EXPECT_NE(std::find(targets.begin(), targets.end(), r.nodes.back()), targets.end());
  ASSERT_EQ(r.edges.size(), r.nodes.size() - 1);
  std::set<std::pair<EdgeKey, EdgeType>> edges;
  for (const Edge& e : map.edges) edges.insert({{e.source.value, e.target.value}, e.type});
  int cost = 0;
  for (std::size_t k = 0; k < r.edges.size(); ++k) {
    const std::uint32_t a = r.nodes[k].value, b = r.nodes[k + 1].value;
    EXPECT_TRUE(edges.count({{std::min(a, b), std::max(a, b)}, r.edges[k].type}))
        << "no " << EdgeTypeName(r.edges[k].type) << " edge " << a << "-" << b;
    EXPECT_EQ(r.edges[k].weight, r.edges[k].type == EdgeType::kIntra ? 1 : 0);
    cost += r.edges[k].weight;
  }
  EXPECT_EQ(r.cost, cost);
  // Tracks tile the plan; inside a track only inter edges, between tracks intra.
  ASSERT_FALSE(r.tracks.empty());
  EXPECT_EQ(r.tracks.front().first_step, 0u);
  EXPECT_EQ(r.tracks.back().last_step, r.nodes.size() - 1);
  for (std::size_t t = 0; t < r.tracks.size(); ++t) {
    for (std::size_t k = r.tracks[t].first_step; k < r.tracks[t].last_step; ++k)
      EXPECT_EQ(r.edges[k].type, EdgeType::kInter);
    if (t + 1 < r.tracks.size()) {
      EXPECT_EQ(r.tracks[t + 1].first_step, r.tracks[t].last_step + 1);
      EXPECT_EQ(r.edges[r.tracks[t].last_step].type, EdgeType::kIntra);
    }
  }
  EXPECT_EQ(static_cast<int>(r.tracks.size()), r.cost + 1);
}

TEST(Planner, MatchesDijkstraOnRandomGraphs) {
  std::mt19937 rng(42);
  int found = 0, unreachable = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const TopologicalMap map = RandomGraphMap(rng);
    if (map.NumNodes() == 0) continue;
    const Planner planner(map, PlanMode::kIntraDt);
    for (int q = 0; q < 4; ++q) {
      const auto sources = RandomSet(rng, map.NumNodes()), targets = RandomSet(rng, map.NumNodes());
      const std::vector<int> ref = Dijkstra(map, sources);
      int best = kInf;
      for (NodeId t : targets) best = std::min(best, ref[t.value]);
      const PlanResult r = planner.Plan(sources, targets);
      if (best == kInf) {
        EXPECT_EQ(r.status, PlanResult::Status::kUnreachable);
        EXPECT_TRUE(r.nodes.empty());
        ++unreachable;
        continue;
      }
      EXPECT_EQ(r.cost, best);
      ExpectValidPlan(map, r, sources, targets);
      ++found;
      // Distances from the goal set: Dijkstra from it (the graph is undirected).
      EXPECT_EQ(planner.DistancesTo(targets), [&] {
        std::vector<int> d = Dijkstra(map, targets);
        for (int& x : d) x = x == kInf ? Planner::kUnreachable : x;
        return d;
      }());
    }
  }
  EXPECT_GT(found, 100);
  EXPECT_GT(unreachable, 20);
}

TEST(Planner, DistancesToEqualsPerNodePlans) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 60; ++trial) {
    const TopologicalMap map = RandomGraphMap(rng);
    if (map.NumNodes() == 0) continue;
    const Planner planner(map, PlanMode::kIntraDt);
    const auto goals = RandomSet(rng, map.NumNodes());
    const std::vector<int> d = planner.DistancesTo(goals);
    for (std::uint32_t i = 0; i < map.NumNodes(); ++i) {
      const PlanResult r = planner.Plan({NodeId(i)}, goals);
      EXPECT_EQ(d[i], r.status == PlanResult::Status::kFound ? r.cost : Planner::kUnreachable);
    }
  }
}

// Frame 0: nodes 0..2; frame 1: 3..4; frame 2: 5..6.
TopologicalMap ChainMap() {
  TopologicalMap map = testing::RandomMap({3, 2, 2}, 0, 1);
  auto add = [&](std::uint32_t a, std::uint32_t b, EdgeType t) {
    map.edges.push_back(MakeEdge(NodeId(a), NodeId(b), t));
  };
  add(0, 3, EdgeType::kInter);  // track 0 -> 3
  add(3, 4, EdgeType::kIntra);  // hop
  add(4, 5, EdgeType::kInter);  // track 4 -> 5
  add(0, 1, EdgeType::kIntra);
  add(1, 2, EdgeType::kIntra);
  add(2, 6, EdgeType::kInter);
  return map;
}

TEST(Planner, TracksAndHops) {
  const TopologicalMap map = ChainMap();
  const Planner planner(map, PlanMode::kIntraDt);
  const PlanResult r = planner.Plan({NodeId(0)}, {NodeId(5)});
  ASSERT_EQ(r.status, PlanResult::Status::kFound);
  EXPECT_EQ(r.nodes, (std::vector<NodeId>{NodeId(0), NodeId(3), NodeId(4), NodeId(5)}));
  EXPECT_EQ(r.cost, 1);
  ASSERT_EQ(r.tracks.size(), 2u);
  EXPECT_EQ(r.tracks[0].first_step, 0u);
  EXPECT_EQ(r.tracks[0].last_step, 1u);
  EXPECT_EQ(r.tracks[1].first_step, 2u);
  EXPECT_EQ(r.tracks[1].last_step, 3u);
  // Node 1 has intra edges on both sides: a track of one node.
  const PlanResult s = planner.Plan({NodeId(0)}, {NodeId(2)});
  EXPECT_EQ(s.nodes, (std::vector<NodeId>{NodeId(0), NodeId(1), NodeId(2)}));
  ASSERT_EQ(s.tracks.size(), 3u);
  EXPECT_EQ(s.tracks[1].first_step, 1u);
  EXPECT_EQ(s.tracks[1].last_step, 1u);
  ExpectValidPlan(map, s, {NodeId(0)}, {NodeId(2)});
}

TEST(Planner, SourceIsTargetAndMultiSource) {
  const TopologicalMap map = ChainMap();
  const Planner planner(map, PlanMode::kIntraDt);
  const PlanResult same = planner.Plan({NodeId(4)}, {NodeId(4)});
  EXPECT_EQ(same.status, PlanResult::Status::kFound);
  EXPECT_EQ(same.cost, 0);
  EXPECT_EQ(same.nodes, std::vector<NodeId>{NodeId(4)});
  EXPECT_TRUE(same.edges.empty());
  ASSERT_EQ(same.tracks.size(), 1u);
  // From 3, 3-4-5 costs 1; from 2, 2-1-0-3-4-5 costs 3: the cheaper source wins.
  EXPECT_EQ(planner.Plan({NodeId(2), NodeId(3)}, {NodeId(5)}).cost, 1);
  // Free pairs (4, 5) and (2, 6) beat every pair involving source 1.
  const PlanResult best = planner.Plan({NodeId(1), NodeId(4), NodeId(2)}, {NodeId(6), NodeId(5)});
  EXPECT_EQ(best.cost, 0);
  ASSERT_EQ(best.nodes.size(), 2u);
  EXPECT_NE(best.nodes.front(), NodeId(1));
  EXPECT_EQ(planner.Plan({NodeId(1), NodeId(0)}, {NodeId(5), NodeId(6)}).cost, 1);
  EXPECT_EQ(planner.DistancesTo({NodeId(5)})[0], 1);
}

TEST(Planner, Unreachable) {
  TopologicalMap map = ChainMap();
  map.edges.pop_back();  // drop 2-6: node 6 is isolated
  const Planner planner(map, PlanMode::kIntraDt);
  const PlanResult r = planner.Plan({NodeId(0), NodeId(1)}, {NodeId(6)});
  EXPECT_EQ(r.status, PlanResult::Status::kUnreachable);
  EXPECT_TRUE(r.nodes.empty());
  EXPECT_TRUE(r.tracks.empty());
  const auto d = planner.DistancesTo({NodeId(6)});
  EXPECT_EQ(d[6], 0);
  EXPECT_EQ(d[0], Planner::kUnreachable);
  // The caller's value for unreachable nodes, the rest unchanged.
  std::vector<int> expected = d;
  for (int& v : expected)
    if (v == Planner::kUnreachable) v = -1;
  EXPECT_EQ(planner.DistancesTo({NodeId(6)}, -1), expected);
}

TEST(Planner, RejectsBadInput) {
  TopologicalMap map = ChainMap();
  const Planner planner(map, PlanMode::kIntraDt);
  EXPECT_THROW(planner.Plan({}, {NodeId(1)}), Error);
  EXPECT_THROW(planner.Plan({NodeId(1)}, {}), Error);
  EXPECT_THROW(planner.Plan({NodeId(7)}, {NodeId(1)}), Error);
  EXPECT_THROW(planner.Plan({NodeId(1)}, {NodeId()}), Error);
  EXPECT_THROW(planner.DistancesTo({}), Error);
  EXPECT_THROW(planner.DistancesTo({NodeId(99)}), Error);
  EXPECT_THROW(planner.NodesOfFrame(FrameId(3)), Error);
  map.edges.push_back(Edge{NodeId(1), NodeId(70), EdgeType::kIntra, 0.f});
  EXPECT_THROW(Planner(map, PlanMode::kIntraDt), Error);
  EXPECT_THROW(ParsePlanMode("dijkstra"), Error);
  for (PlanMode m : {PlanMode::kIntraDt, PlanMode::kIntraAll, PlanMode::kDaAll})
    EXPECT_EQ(ParsePlanMode(PlanModeName(m)), m);
}

TEST(Planner, NodesOfFrame) {
  const TopologicalMap map = testing::RandomMap({2, 0, 3}, 0, 1);
  const Planner planner(map, PlanMode::kIntraAll);
  EXPECT_EQ(planner.NodesOfFrame(FrameId(0)), (std::vector<NodeId>{NodeId(0), NodeId(1)}));
  EXPECT_TRUE(planner.NodesOfFrame(FrameId(1)).empty());
  EXPECT_EQ(planner.NodesOfFrame(FrameId(2)).size(), 3u);
  EXPECT_EQ(planner.mode(), PlanMode::kIntraAll);
}

// A merged map (issue 26): a step between images of two sessions is typed
// cross-session (costing 0 like an inter edge), one within a session inter,
// in both modes that keep the map's edges.
TEST(Planner, TypesAStepBetweenSessionsCrossSession) {
  TopologicalMap map = testing::RandomMap({2, 2, 2}, 0, 7);
  map.frames[2].session = 1;  // frames 0-1 the first session, frame 2 the second
  map.sessions = {Session{.id = "0123456789abcdef0123456789abcdef", .name = "day"},
                  Session{.id = "fedcba9876543210fedcba9876543210", .name = "night"}};
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra), MakeEdge(NodeId(1), NodeId(2), EdgeType::kInter),
               MakeEdge(NodeId(2), NodeId(3), EdgeType::kIntra), MakeEdge(NodeId(3), NodeId(4), EdgeType::kCrossSession),
               MakeEdge(NodeId(4), NodeId(5), EdgeType::kIntra)};
  for (PlanMode mode : {PlanMode::kIntraDt, PlanMode::kIntraAll}) {
    const PlanResult r = Planner(map, mode).Plan({NodeId(0)}, {NodeId(5)});
    ASSERT_EQ(r.status, PlanResult::Status::kFound) << PlanModeName(mode);
    EXPECT_EQ(r.cost, 3) << PlanModeName(mode);
    ASSERT_EQ(r.edges.size(), 5u) << PlanModeName(mode);
    const EdgeType want[] = {EdgeType::kIntra, EdgeType::kInter, EdgeType::kIntra, EdgeType::kCrossSession,
                             EdgeType::kIntra};
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(r.edges[k].type, want[k]) << PlanModeName(mode) << " step " << k << ": "
                                          << EdgeTypeName(r.edges[k].type);
      EXPECT_EQ(r.edges[k].weight, want[k] == EdgeType::kIntra ? 1 : 0);
    }
    ASSERT_EQ(r.tracks.size(), 4u);  // hops cut tracks; the step between sessions does not
    EXPECT_EQ(r.tracks[2].first_step, 3u);
    EXPECT_EQ(r.tracks[2].last_step, 4u);
  }
}

}  // namespace
}  // namespace robohop
