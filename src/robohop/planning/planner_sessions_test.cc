// Plan modes on a map of two sessions (issue 26): the demo's frames 0-4 and
// 3-7 mapped apart and merged by sessions::MergeMaps (sessions/merged_demo.h).
#include <algorithm>
#include <cstdlib>
#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "robohop/mapping/map_builder.h"
#include "robohop/planning/planner.h"
#include "robohop/sessions/merged_demo.h"

namespace robohop {
namespace {

TopologicalMap MergedDemoMap() { return sessions::MakeMergedDemo().map; }

std::vector<NodeId> NodesOfSession(const TopologicalMap& map, std::uint32_t s) {
  std::vector<NodeId> out;
  const auto [first, end] = map.SessionNodes(s);
  for (std::uint32_t i = first.value; i < end.value; ++i) out.push_back(NodeId(i));
  return out;
}

// DA-All recomputes the inter edges within each session and keeps the
// map's cross-session edges (cost 0): a plan from session 0's first frame
// to session 1's last crosses over one of them, and every inter step joins
// frames of one session within the window. Without the stored links the
// sessions stay apart: no window edge joins session 0's last frame to
// session 1's first, though they are neighbours in the frame list.
TEST(PlannerSessions, DaAllKeepsTheMapsCrossSessionEdgesAndNoWindowEdgeCrossesSessions) {
  const TopologicalMap map = MergedDemoMap();
  ASSERT_EQ(map.NumSessions(), 2u);
  ASSERT_GT(map.CountEdges(EdgeType::kCrossSession), 0u) << "the sessions are not linked (test premise)";
  std::set<std::pair<std::uint32_t, std::uint32_t>> links;
  for (const Edge& e : map.edges)
    if (e.type == EdgeType::kCrossSession) links.insert(std::minmax(e.source.value, e.target.value));
  const int window = 3;
  const Planner da(map, PlanMode::kDaAll, window);
  const FrameId last(static_cast<std::uint32_t>(map.NumFrames() - 1));
  ASSERT_EQ(map.frames[0].session, 0u);
  ASSERT_EQ(map.frames[last.value].session, 1u);
  const PlanResult r = da.Plan(da.NodesOfFrame(FrameId(0)), da.NodesOfFrame(last));
  ASSERT_EQ(r.status, PlanResult::Status::kFound) << "da-all: session 1 unreachable from session 0";
  std::size_t cross = 0;
  for (std::size_t k = 0; k < r.edges.size(); ++k) {
    const std::uint32_t a = r.nodes[k].value, b = r.nodes[k + 1].value;
    const Frame& fa = map.frames[map.nodes[a].frame.value];
    const Frame& fb = map.frames[map.nodes[b].frame.value];
    switch (r.edges[k].type) {
      case EdgeType::kCrossSession:
        ++cross;
        EXPECT_NE(fa.session, fb.session) << "step " << k;
        EXPECT_TRUE(links.count(std::minmax(a, b))) << "step " << k << ": " << a << "-" << b
                                                    << " is no cross-session edge of the map";
        EXPECT_EQ(r.edges[k].weight, 0);
        break;
      case EdgeType::kInter: {
        EXPECT_EQ(fa.session, fb.session) << "step " << k;
        const int dt = std::abs(static_cast<int>(fa.id.value) - static_cast<int>(fb.id.value));
        EXPECT_GE(dt, 1) << "step " << k;
        EXPECT_LE(dt, window) << "step " << k;
        break;
      }
      case EdgeType::kIntra:
        EXPECT_EQ(fa.id, fb.id) << "step " << k;
        break;
    }
  }
  EXPECT_GE(cross, 1u);

  // The same map without its cross-session edges: session 1 is out of
  // reach of every node of session 0, even with a window over both.
  TopologicalMap apart = map;
  std::erase_if(apart.edges, [](const Edge& e) { return e.type == EdgeType::kCrossSession; });
  const auto [s1_first, s1_end] = apart.SessionFrames(1);
  ASSERT_EQ(s1_first.value, apart.SessionFrames(0).second.value);  // adjacent in the frame list
  for (int w : {1, 3, static_cast<int>(apart.NumFrames())}) {
    const Planner alone(apart, PlanMode::kDaAll, w);
    const std::vector<int> d = alone.DistancesTo(NodesOfSession(apart, 1), -1);
    for (const NodeId n : NodesOfSession(apart, 0))
      ASSERT_EQ(d[n.value], -1) << "window " << w << ": node " << n.value << " of session 0 reaches session 1";
  }
}

}  // namespace
}  // namespace robohop
