// Inter-image edges (Eq. 1) against a brute-force reference.
#include <map>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"
#include "robohop/testing/test_maps.h"

namespace robohop {
namespace {

using testing::RandomMap;
using Key = std::pair<std::uint32_t, std::uint32_t>;

// Brute force, written from the paper's Eq. 1 and the options' documentation:
// the circular frame pairs are enumerated with modular arithmetic.
std::map<Key, float> Reference(const TopologicalMap& map, const GraphOptions& o,
                               std::uint32_t first_frame = 0) {
  const int f = static_cast<int>(map.NumFrames());
  const auto off = FrameOffsets(map);
  std::set<std::tuple<int, int, bool>> pairs;  // (t, t', consecutive)
  for (int t = 0; t < f; ++t)
    for (int d = 1; d <= o.inter_window; ++d) {
      if (t + d < f) {
        if (t + d >= static_cast<int>(first_frame)) pairs.insert({t, t + d, d == 1});
      } else if (o.close_loop && f > o.inter_window && first_frame < static_cast<std::uint32_t>(f)) {
        const int tp = (t + d) % f;
        if (t - tp > o.inter_window) pairs.insert({t, tp, d == 1});  // else a regular pair
      }
    }
  std::map<Key, float> out;
  for (auto [t, tp, consecutive] : pairs) {
    bool any = false;
    double best = -2;
    Key best_pair;
    for (std::uint32_t i = off[t]; i < off[t + 1]; ++i) {
      double top = -2;
      std::uint32_t arg = 0;
      for (std::uint32_t j = off[tp]; j < off[tp + 1]; ++j) {
        double s = 0;
        for (Eigen::Index c = 0; c < map.descriptors.cols(); ++c)
          s += double(map.descriptors(i, c)) * map.descriptors(j, c);
        if (s > top) top = s, arg = j;
        if (s > best) best = s, best_pair = {std::min(i, j), std::max(i, j)};
      }
      if (off[tp] == off[tp + 1]) continue;
      if (o.associate_all || top > o.inter_threshold) {
        out[{std::min(i, arg), std::max(i, arg)}] = static_cast<float>(top);
        any = true;
      }
    }
    if (!any && consecutive && o.fallback_edge && best > -2) out[best_pair] = static_cast<float>(best);
  }
  return out;
}

std::map<Key, float> AsMap(const std::vector<Edge>& edges) {
  std::map<Key, float> out;
  for (const Edge& e : edges) {
    EXPECT_EQ(e.type, EdgeType::kInter);
    EXPECT_TRUE(out.emplace(Key{e.source.value, e.target.value}, e.similarity).second)
        << "duplicate edge";
  }
  return out;
}

void ExpectSame(const std::map<Key, float>& got, const std::map<Key, float>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (auto [k, s] : want) {
    auto it = got.find(k);
    ASSERT_NE(it, got.end()) << k.first << "-" << k.second;
    EXPECT_NEAR(it->second, s, 1e-5);
  }
}

TEST(InterEdges, MatchesReference) {
  int trial = 0;
  for (int window : {1, 2, 3, 5})
    for (float theta : {0.2f, 0.6f, 0.95f})
      for (bool loop : {false, true})
        for (bool all : {false, true}) {
          const TopologicalMap map =
              RandomMap({4, 6, 0, 5, 3, 7, 1, 6}, 6, static_cast<std::uint32_t>(100 + trial++));
          GraphOptions o;
          o.inter_window = window;
          o.inter_threshold = theta;
          o.close_loop = loop;
          o.associate_all = all;
          SCOPED_TRACE(::testing::Message() << "window " << window << " theta " << theta
                                            << " loop " << loop << " all " << all);
          ExpectSame(AsMap(BuildInterEdges(map, o)), Reference(map, o));
          o.fallback_edge = false;
          ExpectSame(AsMap(BuildInterEdges(map, o)), Reference(map, o));
        }
}

TEST(InterEdges, OneDirectionFromEarlierFrame) {
  // Two nodes of frame 0 both match the single node of frame 1: Eq. 1 from
  // t to t' gives both edges (the reverse direction would give one).
  TopologicalMap map = RandomMap({2, 1}, 2, 1);
  map.descriptors << 1, 0, 0.8f, 0.6f, 0.96f, 0.28f;
  GraphOptions o;
  o.inter_threshold = 0.5f;
  const auto got = AsMap(BuildInterEdges(map, o));
  EXPECT_EQ(got.size(), 2u);
  EXPECT_NEAR(got.at({0, 2}), 0.96f, 1e-6);
  EXPECT_NEAR(got.at({1, 2}), 0.8f * 0.96f + 0.6f * 0.28f, 1e-6);
}

TEST(InterEdges, FallbackKeepsConsecutiveFramesConnected) {
  const TopologicalMap map = RandomMap({5, 5, 5, 5, 5, 5}, 32, 9);
  GraphOptions o;
  o.inter_threshold = 0.999f;  // nothing passes
  const auto edges = BuildInterEdges(map, o);
  ASSERT_EQ(edges.size(), 5u);  // one per consecutive pair, none for t'-t > 1
  std::set<std::pair<std::uint32_t, std::uint32_t>> frame_pairs;
  for (const Edge& e : edges)
    frame_pairs.insert({map.nodes[e.source.value].frame.value, map.nodes[e.target.value].frame.value});
  EXPECT_EQ(frame_pairs, (std::set<std::pair<std::uint32_t, std::uint32_t>>{
                             {0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}}));
  o.fallback_edge = false;
  EXPECT_TRUE(BuildInterEdges(map, o).empty());
  o.fallback_edge = true;
  o.close_loop = true;
  EXPECT_EQ(BuildInterEdges(map, o).size(), 6u);  // plus (5, 0)
}

std::set<Key> FramePairs(const TopologicalMap& map, const std::vector<Edge>& edges) {
  std::set<Key> out;
  for (const Edge& e : edges)
    out.insert({map.nodes[e.source.value].frame.value, map.nodes[e.target.value].frame.value});
  return out;
}

TEST(InterEdges, CloseLoopPairs) {
  GraphOptions o;
  o.associate_all = true;
  o.close_loop = true;
  o.inter_window = 3;
  auto pairs = [&](int frames) {
    const TopologicalMap m = RandomMap(std::vector<int>(frames, 2), 4, 5);
    return FramePairs(m, BuildInterEdges(m, o));
  };
  EXPECT_EQ(pairs(3), (std::set<Key>{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(pairs(4), (std::set<Key>{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}));
  EXPECT_EQ(pairs(5).size(), 9u + 1u);  // 4+3+2 regular + closing (4, 0)
  EXPECT_TRUE(pairs(5).count({0, 4}));
  const auto eight = pairs(8);
  for (Key k : {Key{0, 5}, Key{0, 6}, Key{1, 6}, Key{0, 7}, Key{1, 7}, Key{2, 7}})
    EXPECT_TRUE(eight.count(k)) << k.first << "," << k.second;
  EXPECT_EQ(eight.size(), 18u + 6u);  // 7+6+5 regular + 6 closing
}

TEST(InterEdges, FirstFrameComputesOnlyNewPairs) {
  const TopologicalMap map = RandomMap({4, 5, 3, 6, 4, 5, 2}, 8, 21);
  GraphOptions o;
  o.inter_threshold = 0.4f;
  const auto full = AsMap(BuildInterEdges(map, o));
  for (std::uint32_t first : {0u, 1u, 3u, 6u, 7u}) {
    // Appending: the edges of the prefix map plus the new pairs give the full set.
    TopologicalMap prefix = map;
    const auto off = FrameOffsets(map);
    prefix.frames.resize(first);
    prefix.nodes.resize(off[first]);
    prefix.segments.resize(off[first]);
    prefix.descriptors.conservativeResize(off[first], Eigen::NoChange);
    auto merged = AsMap(BuildInterEdges(prefix, o));
    const auto tail = BuildInterEdges(map, o, FrameId(first));
    for (const Edge& e : tail) {
      EXPECT_GE(map.nodes[e.target.value].frame.value, first);
      merged[{e.source.value, e.target.value}] = e.similarity;
    }
    ExpectSame(merged, full);
    ExpectSame(AsMap(tail), Reference(map, o, first));
  }
  EXPECT_THROW(BuildInterEdges(map, o, FrameId(8)), Error);
  o.close_loop = true;
  EXPECT_TRUE(BuildInterEdges(map, o, FrameId(7)).empty());
  ExpectSame(AsMap(BuildInterEdges(map, o, FrameId(6))), Reference(map, o, 6));
}

TEST(AssociateFrames, Basics) {
  const TopologicalMap map = RandomMap({4, 3}, 5, 2);
  const Matrix a = map.descriptors.topRows(4), b = map.descriptors.bottomRows(3);
  const auto all = AssociateFrames(a, NodeId(0), b, NodeId(4), 1.f, false, true);
  EXPECT_EQ(all.size(), 4u);  // one per row of a, distinct sources
  EXPECT_TRUE(AssociateFrames(a, NodeId(0), b, NodeId(4), 1.f, false, false).empty());
  const auto fb = AssociateFrames(a, NodeId(0), b, NodeId(4), 1.f, true, false);
  ASSERT_EQ(fb.size(), 1u);
  float best = -2;
  for (const Edge& e : all) best = std::max(best, e.similarity);
  EXPECT_FLOAT_EQ(fb[0].similarity, best);
  // Node ids offset by the given firsts.
  const auto shifted = AssociateFrames(a, NodeId(100), b, NodeId(10), 1.f, false, true);
  for (const Edge& e : shifted) {
    EXPECT_GE(e.source.value, 10u);
    EXPECT_LT(e.source.value, 13u);
    EXPECT_GE(e.target.value, 100u);
  }
  EXPECT_TRUE(AssociateFrames(Matrix(0, 5), NodeId(0), b, NodeId(4), 0.f, true, true).empty());
  EXPECT_THROW(AssociateFrames(a, NodeId(0), b, NodeId(2), 0.f, true, true), Error);
  EXPECT_THROW(AssociateFrames(a, NodeId(0), Matrix::Ones(3, 2), NodeId(4), 0.f, true, true), Error);
}

TEST(InterEdges, RejectsBadInput) {
  TopologicalMap map = RandomMap({3, 3}, 4, 1);
  GraphOptions o;
  o.inter_window = 0;
  EXPECT_THROW(BuildInterEdges(map, o), Error);
  map.descriptors.conservativeResize(5, Eigen::NoChange);
  EXPECT_THROW(BuildInterEdges(map, GraphOptions{}), Error);
}

}  // namespace
}  // namespace robohop
