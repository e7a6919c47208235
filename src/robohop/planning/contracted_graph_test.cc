// The contracted graph (issue 28): plans, distances and distance fields on
// the weight-0 components as vertices against the node-level searches they
// replace (the 0-1 BFS ZeroOneBfs and the lexicographic Dijkstra
// LexicographicDistances, kept for Intra-All's hubs) on random graphs: the
// same costs and distances, every plan a valid node path of the map's graph.
#include <algorithm>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "robohop/graph/edges.h"
#include "robohop/planning/planner.h"
#include "robohop/planning/search_graph.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

using internal::kInfinity;
using internal::kNoVertex;

// Random frames with random intra pairs and inter edges, long inter chains
// (tracks over many frames) and, between two sessions, cross-session edges;
// `zero_density` scales how many nodes the zero-cost edges join.
TopologicalMap RandomMap(std::mt19937& rng, double zero_density) {
  const int frames = 1 + static_cast<int>(rng() % 12);
  std::vector<int> sizes(frames);
  for (int& s : sizes) s = static_cast<int>(rng() % 8);
  TopologicalMap map = testing::RandomMap(sizes, 0, static_cast<std::uint32_t>(rng()));
  for (std::size_t f = frames / 2; f < map.frames.size(); ++f) map.frames[f].session = 1;
  const auto n = static_cast<std::uint32_t>(map.NumNodes());
  if (n == 0) return map;
  const std::vector<std::uint32_t> offsets = FrameOffsets(map);
  const std::uint32_t intra = rng() % (2 * n + 1), zero = static_cast<std::uint32_t>(zero_density * (rng() % (n + 1)));
  for (std::uint32_t k = 0; k < intra; ++k) {  // two nodes of one frame
    const std::uint32_t a = rng() % n, f = map.nodes[a].frame.value;
    const std::uint32_t b = offsets[f] + rng() % (offsets[f + 1] - offsets[f]);
    if (a != b) map.edges.push_back(MakeEdge(NodeId(a), NodeId(b), EdgeType::kIntra));
  }
  for (std::uint32_t k = 0; k < zero; ++k) {  // nodes of two frames, mostly near
    const std::uint32_t a = rng() % n, b = std::min<std::uint32_t>(n - 1, a + rng() % 12);
    if (map.nodes[a].frame == map.nodes[b].frame) continue;
    const bool same_session = map.frames[map.nodes[a].frame.value].session ==
                              map.frames[map.nodes[b].frame.value].session;
    map.edges.push_back(MakeEdge(NodeId(a), NodeId(b), same_session ? EdgeType::kInter : EdgeType::kCrossSession));
  }
  return map;
}

std::vector<std::uint32_t> RandomSet(std::mt19937& rng, std::uint32_t n) {
  std::vector<std::uint32_t> out;
  for (int k = 1 + static_cast<int>(rng() % 3); k > 0; --k) out.push_back(rng() % n);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<NodeId> Ids(const std::vector<std::uint32_t>& v) {
  std::vector<NodeId> out;
  for (std::uint32_t x : v) out.push_back(NodeId(x));
  return out;
}

internal::SearchGraph NodeGraph(const TopologicalMap& map) {
  internal::SearchGraph g;
  g.num_nodes = static_cast<std::uint32_t>(map.NumNodes());
  g.num_frames = static_cast<std::uint32_t>(map.NumFrames());
  g.frame_offsets = FrameOffsets(map);
  internal::BuildAdjacency({{&map.edges, true, true, true}}, &g);
  return g;
}

// Whether a and b are joined by an edge of the map of `type`.
bool HasEdge(const TopologicalMap& map, std::uint32_t a, std::uint32_t b, EdgeType type) {
  for (const Edge& e : map.edges)
    if (e.type == type && std::minmax(e.source.value, e.target.value) == std::minmax(a, b)) return true;
  return false;
}

TEST(ContractedGraph, ComponentsAreTheZeroCostComponentsNumberedBySmallestNode) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const TopologicalMap map = RandomMap(rng, 1.0);
    if (map.NumNodes() == 0) continue;
    const internal::SearchGraph g = NodeGraph(map);
    internal::ContractedGraph c;
    internal::Contract(g, &c);
    const std::uint32_t n = g.num_nodes;
    // Same component <=> 0-1 distance 0 (a 0-1 BFS from the node).
    internal::SearchState state;
    for (std::uint32_t u = 0; u < n; ++u) {
      internal::ZeroOneBfs(g, {u}, false, nullptr, &state);
      for (std::uint32_t v = 0; v < n; ++v)
        EXPECT_EQ(c.component[u] == c.component[v], state.Distance(v) == 0) << u << " " << v;
    }
    std::uint32_t seen = 0;
    for (std::uint32_t u = 0; u < n; ++u) {
      ASSERT_LE(c.component[u], seen);  // numbered in order of first node
      if (c.component[u] == seen) ++seen;
    }
    for (std::uint32_t a = 0; a < c.num_components; ++a) {  // members: sorted, of their component
      ASSERT_LT(c.member_offsets[a], c.member_offsets[a + 1]);
      for (std::uint32_t p = c.member_offsets[a]; p < c.member_offsets[a + 1]; ++p) {
        EXPECT_EQ(c.component[c.members[p]], a);
        if (p > c.member_offsets[a]) EXPECT_LT(c.members[p - 1], c.members[p]);
      }
    }
    EXPECT_EQ(seen, c.num_components);
    EXPECT_EQ(c.member_offsets[c.num_components], n);
    // Rows: sorted, distinct, no loop, symmetric, exactly the unit edges.
    std::set<std::pair<std::uint32_t, std::uint32_t>> want, got;
    for (std::uint32_t u = 0; u < n; ++u)
      for (std::uint32_t k = g.offsets[u]; k < g.offsets[u + 1]; ++k)
        if ((g.adjacency[k] & 1) && c.component[u] != c.component[g.adjacency[k] >> 1])
          want.insert({c.component[u], c.component[g.adjacency[k] >> 1]});
    for (std::uint32_t a = 0; a < c.num_components; ++a)
      for (std::uint32_t k = c.offsets[a]; k < c.offsets[a + 1]; ++k) {
        if (k > c.offsets[a]) EXPECT_LT(c.adjacency[k - 1], c.adjacency[k]);
        got.insert({a, c.adjacency[k]});
        // The link: a unit edge of the graph from a node of a to one of the neighbour.
        const auto u = static_cast<std::uint32_t>(c.links[k] >> 32), v = static_cast<std::uint32_t>(c.links[k]);
        EXPECT_EQ(c.component[u], a);
        EXPECT_EQ(c.component[v], c.adjacency[k]);
        EXPECT_TRUE(std::binary_search(g.adjacency.begin() + g.offsets[u], g.adjacency.begin() + g.offsets[u + 1],
                                       (v << 1) | 1u));
      }
    EXPECT_EQ(got, want);
  }
}

// Plans, distances and fields against the node-level searches, at three
// densities of zero-cost edges (few: components of one or two nodes; many:
// a few big components).
void ExpectSameAsTheNodeLevelSearches(std::uint32_t seed);

TEST(ContractedGraph, PlansDistancesAndFieldsEqualTheNodeLevelSearches) { ExpectSameAsTheNodeLevelSearches(28); }

// The portable level expansion (the AVX-512 one is the default where the
// CPU has it, as here on x86-64 with AVX-512).
TEST(ContractedGraph, ThePortableBfsEqualsTheNodeLevelSearchesToo) {
  internal::UseAvx512Bfs(false);
  ExpectSameAsTheNodeLevelSearches(29);
  internal::UseAvx512Bfs(true);
}

void ExpectSameAsTheNodeLevelSearches(std::uint32_t seed) {
  std::mt19937 rng(seed);
  int found = 0, unreachable = 0, hops_seen = 0, steps_seen = 0;
  for (double density : {0.3, 1.0, 3.0})
    for (int trial = 0; trial < 250; ++trial) {
      const TopologicalMap map = RandomMap(rng, density);
      if (map.NumNodes() == 0) continue;
      const auto n = static_cast<std::uint32_t>(map.NumNodes());
      const internal::SearchGraph g = NodeGraph(map);
      const Planner planner(map, PlanMode::kIntraDt);
      internal::SearchState state;
      for (int q = 0; q < 4; ++q) {
        const std::vector<std::uint32_t> src = RandomSet(rng, n), dst = RandomSet(rng, n);
        // The old search: cost of the cheapest target.
        internal::ZeroOneBfs(g, src, false, nullptr, &state);
        std::uint32_t best = kInfinity;
        for (std::uint32_t t : dst) best = std::min(best, state.Distance(t));
        const PlanResult r = planner.Plan(Ids(src), Ids(dst));
        if (best == kInfinity) {
          EXPECT_EQ(r.status, PlanResult::Status::kUnreachable);
          EXPECT_TRUE(r.nodes.empty() && r.edges.empty() && r.tracks.empty());
          ++unreachable;
        } else {
          ++found;
          ASSERT_EQ(r.status, PlanResult::Status::kFound);
          EXPECT_EQ(r.cost, static_cast<int>(best));
          ASSERT_FALSE(r.nodes.empty());
          EXPECT_TRUE(std::binary_search(src.begin(), src.end(), r.nodes.front().value));
          EXPECT_TRUE(std::binary_search(dst.begin(), dst.end(), r.nodes.back().value));
          ASSERT_EQ(r.edges.size() + 1, r.nodes.size());
          int cost = 0;
          for (std::size_t k = 0; k < r.edges.size(); ++k) {
            const std::uint32_t a = r.nodes[k].value, b = r.nodes[k + 1].value;
            EXPECT_TRUE(HasEdge(map, a, b, r.edges[k].type))
                << "no " << EdgeTypeName(r.edges[k].type) << " edge " << a << "-" << b;
            EXPECT_EQ(r.edges[k].weight, r.edges[k].type == EdgeType::kIntra ? 1 : 0);
            const bool two_sessions = map.frames[map.nodes[a].frame.value].session !=
                                      map.frames[map.nodes[b].frame.value].session;
            if (r.edges[k].type != EdgeType::kIntra)
              EXPECT_EQ(r.edges[k].type == EdgeType::kCrossSession, two_sessions);
            cost += r.edges[k].weight;
          }
          EXPECT_EQ(cost, r.cost);
          EXPECT_EQ(static_cast<int>(r.tracks.size()), r.cost + 1);
          // Each node at most once: a shortest path never repeats one.
          std::set<std::uint32_t> distinct;
          for (NodeId v : r.nodes) distinct.insert(v.value);
          EXPECT_EQ(distinct.size(), r.nodes.size());
          // Deterministic: the same plan again.
          const PlanResult again = planner.Plan(Ids(src), Ids(dst));
          EXPECT_EQ(again.nodes, r.nodes);
          hops_seen += r.cost > 1;
        }
        // Distances and fields from the target set against the old searches.
        internal::ZeroOneBfs(g, dst, true, nullptr, &state);
        std::vector<int> want(n);
        for (std::uint32_t i = 0; i < n; ++i)
          want[i] = state.Distance(i) == kInfinity ? -1 : static_cast<int>(state.Distance(i));
        EXPECT_EQ(planner.DistancesTo(Ids(dst), -1), want);
        std::vector<std::uint32_t> hops, steps;
        internal::LexicographicDistances(g, dst, &hops, &steps);
        const Planner::DistanceField field = planner.DistanceFieldTo(Ids(dst));
        for (std::uint32_t i = 0; i < n; ++i) {
          EXPECT_EQ(field.hops[i], hops[i] == kInfinity ? Planner::kUnreachable : static_cast<int>(hops[i])) << i;
          EXPECT_EQ(field.track_steps[i], steps[i] == kInfinity ? Planner::kUnreachable : static_cast<int>(steps[i]))
              << i;
          steps_seen += steps[i] != kInfinity && steps[i] > 1;
        }
      }
    }
  EXPECT_GT(found, 600);
  EXPECT_GT(unreachable, 100);
  EXPECT_GT(hops_seen, 200);
  EXPECT_GT(steps_seen, 200);
}

// DA-All is searched contracted too (no hubs): its plans against the 0-1
// BFS over the same adjacency.
TEST(ContractedGraph, DaAllPlansEqualTheNodeLevelSearch) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<int> sizes(2 + rng() % 5);
    for (int& s : sizes) s = 1 + static_cast<int>(rng() % 6);
    TopologicalMap map = testing::RandomMap(sizes, 8, static_cast<std::uint32_t>(rng()));
    const Planner da(map, PlanMode::kDaAll, 1 + static_cast<int>(rng() % 2));
    const auto n = static_cast<std::uint32_t>(map.NumNodes());
    for (std::uint32_t g = 0; g < n; g += 3) {
      const std::vector<int> d = da.DistancesTo({NodeId(g)});
      for (std::uint32_t s = 0; s < n; ++s) {
        const PlanResult r = da.Plan({NodeId(s)}, {NodeId(g)});
        EXPECT_EQ(r.status == PlanResult::Status::kFound ? r.cost : Planner::kUnreachable, d[s]);
      }
    }
  }
}

}  // namespace
}  // namespace robohop
