// Scripted observations drive both controllers through their states.
#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/graph/edges.h"
#include "robohop/navigation/test_observations.h"
#include "robohop/navigation/continuous_controller.h"
#include "robohop/navigation/discrete_controller.h"
#include "robohop/navigation/goal_distances.h"
#include "robohop/navigation/localize_frame.h"
#include "robohop/planning/planner.h"

namespace robohop::navigation {
namespace {

using namespace testing;  // Seg, OneHot, Obs, kDim, kImage (test_observations.h)

// `frames` frames with one node each, node i of descriptor class i, area
// 800 px (10% of a 100 x 80 image); consecutive nodes joined by inter edges.
TopologicalMap ChainMap(int frames, int nodes_per_frame = 1) {
  TopologicalMap map;
  std::vector<int> ids;
  for (int f = 0; f < frames; ++f) {
    map.frames.push_back({FrameId(f), "", kImage.width, kImage.height});
    for (int k = 0; k < nodes_per_frame; ++k) {
      const auto n = static_cast<std::uint32_t>(map.nodes.size());
      map.nodes.push_back({NodeId(n), FrameId(f), static_cast<std::uint32_t>(k), 50.f, 40.f});
      map.segments.push_back(Seg(50, 800));
      ids.push_back(static_cast<int>(n) % kDim);
    }
  }
  map.descriptors = OneHot(ids);
  return map;
}

TEST(DiscreteController, LostTrackHopDone) {
  const TopologicalMap map = ChainMap(3);
  DiscreteOptions opt;
  opt.lookahead = 0;
  DiscreteController c(map, map.descriptors, {NodeId(0), NodeId(1), NodeId(2)}, opt);
  // Nothing of the plan in view: lost, rotating in place.
  Command cmd = c.Step(Obs({{Seg(20, 100), 7}}));
  EXPECT_EQ(cmd.state, ControlState::kLost);
  EXPECT_EQ(cmd.v, 0);
  EXPECT_NE(cmd.omega, 0);
  // Node 0 seen right of centre and small: track, turning right (omega < 0).
  cmd = c.Step(Obs({{Seg(20, 100), 7}, {Seg(80, 200), 0}}));
  EXPECT_EQ(cmd.state, ControlState::kTrack);
  EXPECT_GT(cmd.v, 0);
  EXPECT_LT(cmd.omega, 0);
  ASSERT_EQ(cmd.matches.size(), 1u);
  EXPECT_EQ(cmd.matches[0].segment, 1u);
  EXPECT_NEAR(cmd.area_ratio, 0.25, 1e-9);
  // Lost again to the right: the search turns right, where it was last seen.
  cmd = c.Step(Obs({{Seg(20, 100), 7}}));
  EXPECT_EQ(cmd.state, ControlState::kLost);
  EXPECT_LT(cmd.omega, 0);
  // Left of centre: turning left.
  cmd = c.Step(Obs({{Seg(30, 400), 0}}));
  EXPECT_EQ(cmd.state, ControlState::kTrack);
  EXPECT_GT(cmd.omega, 0);
  // As large as its map segment: hop to node 1.
  cmd = c.Step(Obs({{Seg(50, 800), 0}}));
  EXPECT_EQ(cmd.state, ControlState::kHop);
  EXPECT_EQ(c.plan_step(), 1u);
  cmd = c.Step(Obs({{Seg(50, 900), 1}}));
  EXPECT_EQ(cmd.state, ControlState::kHop);
  EXPECT_EQ(c.plan_step(), 2u);
  // Last node close enough but off-centre: keeps turning, not done.
  cmd = c.Step(Obs({{Seg(95, 1200), 2}}));
  EXPECT_EQ(cmd.state, ControlState::kTrack);
  EXPECT_LT(cmd.omega, 0);
  EXPECT_EQ(cmd.v, 0);  // turning in place
  // Centred but not yet closer than its map view (done_area_ratio): approach.
  cmd = c.Step(Obs({{Seg(52, 900), 2}}));
  EXPECT_EQ(cmd.state, ControlState::kTrack);
  EXPECT_GT(cmd.v, 0);
  // Done once that holds for done_frames (3) frames in a row.
  EXPECT_EQ(c.Step(Obs({{Seg(52, 1200), 2}})).state, ControlState::kTrack);
  EXPECT_EQ(c.Step(Obs({{Seg(52, 1200), 2}})).state, ControlState::kTrack);
  cmd = c.Step(Obs({{Seg(52, 1200), 2}}));
  EXPECT_EQ(cmd.state, ControlState::kDone);
  EXPECT_EQ(cmd.v, 0);
  EXPECT_EQ(cmd.omega, 0);
  EXPECT_TRUE(c.finished());
  EXPECT_EQ(c.Step(Obs({{Seg(52, 900), 5}})).state, ControlState::kDone);
}

// "done" compares the last node's match with the reference node's map
// segment when one is given (the goal's closest view), else with its own.
TEST(DiscreteController, DoneIsJudgedAgainstTheReferenceView) {
  TopologicalMap map = ChainMap(3);
  map.segments[2].area = 400;   // the plan's goal node: a far, small view
  map.segments[1].area = 1600;  // the reference: the goal's closest view
  DiscreteOptions opt;
  opt.done_frames = 1;
  const Observation seen = Obs({{Seg(50, 800), 2}});  // twice the far view, half the close one
  DiscreteController own(map, map.descriptors, {NodeId(2)}, opt);
  Command cmd = own.Step(seen);
  EXPECT_EQ(cmd.state, ControlState::kDone);
  EXPECT_NEAR(cmd.area_ratio, 2.0, 1e-9);
  DiscreteController closest(map, map.descriptors, {NodeId(2)}, opt, NodeId(1));
  cmd = closest.Step(seen);
  EXPECT_EQ(cmd.state, ControlState::kTrack);  // approach on
  EXPECT_NEAR(cmd.area_ratio, 0.5, 1e-9);
  EXPECT_GT(cmd.v, 0);
  EXPECT_EQ(closest.Step(Obs({{Seg(50, 2100), 2}})).state, ControlState::kDone);
  EXPECT_THROW(DiscreteController(map, map.descriptors, {NodeId(2)}, opt, NodeId(3)), Error);
}

// Goal nodes joined by inter-image edges are views of one goal along its
// track: the largest is the closest view (ties: the later frame); intra
// edges and nodes outside the goal set are not followed.
TEST(ClosestGoalView, FollowsTheGoalTrackToItsLargestView) {
  TopologicalMap map = ChainMap(4, 2);  // frame f: nodes 2f, 2f + 1
  for (std::uint32_t f = 0; f + 1 < 4; ++f)
    map.edges.push_back(MakeEdge(NodeId(2 * f + 1), NodeId(2 * f + 2), EdgeType::kInter, 1.f));
  for (std::uint32_t f = 0; f < 4; ++f) map.edges.push_back(MakeEdge(NodeId(2 * f), NodeId(2 * f + 1), EdgeType::kIntra));
  map.segments[2].area = 900;
  map.segments[3].area = 1600;
  map.segments[4].area = 900;
  std::vector<bool> goal(map.NumNodes(), false);
  goal[1] = goal[2] = true;
  EXPECT_EQ(ClosestGoalView(map, map, goal, NodeId(1)), NodeId(2));
  EXPECT_EQ(ClosestGoalView(map, map, goal, NodeId(2)), NodeId(2));
  EXPECT_EQ(ClosestGoalView(map, map, goal, NodeId(5)), NodeId(5));  // not a goal
  // 2 -> 3 is an intra edge (another object): not followed.
  goal[3] = true;
  EXPECT_EQ(ClosestGoalView(map, map, goal, NodeId(1)), NodeId(2));
  // Equal areas along 5 - 6: the later frame.
  goal.assign(map.NumNodes(), false);
  goal[5] = goal[6] = true;
  EXPECT_EQ(ClosestGoalView(map, map, goal, NodeId(5)), NodeId(6));
  // Only the edges of the graph given (e.g. the planning graph) count.
  TopologicalMap no_edges = map;
  no_edges.edges.clear();
  EXPECT_EQ(ClosestGoalView(map, no_edges, goal, NodeId(5)), NodeId(5));
}

TEST(DiscreteController, LookaheadJumpsAndSearchIsBounded) {
  const TopologicalMap map = ChainMap(4);
  DiscreteOptions opt;
  opt.lookahead = 2;
  opt.max_lost_steps = 3;
  DiscreteController c(map, map.descriptors, {NodeId(0), NodeId(1), NodeId(2), NodeId(3)}, opt);
  Command cmd = c.Step(Obs({{Seg(50, 100), 2}}));
  EXPECT_EQ(cmd.state, ControlState::kTrack);
  EXPECT_EQ(c.plan_step(), 2u);  // node 2 seen: nodes 0 and 1 skipped
  for (int i = 0; i < 3; ++i) EXPECT_EQ(c.Step(Obs({{Seg(50, 100), 7}})).state, ControlState::kLost);
  cmd = c.Step(Obs({{Seg(50, 100), 7}}));
  EXPECT_EQ(cmd.state, ControlState::kFailed);
  EXPECT_EQ(cmd.v, 0);
  EXPECT_EQ(cmd.omega, 0);
}

TEST(DiscreteController, RejectsBadInput) {
  const TopologicalMap map = ChainMap(2);
  EXPECT_THROW(DiscreteController(map, map.descriptors, {}), Error);
  EXPECT_THROW(DiscreteController(map, map.descriptors, {NodeId(9)}), Error);
  DiscreteOptions bad;
  bad.hop_area_ratio = 0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("hop_area_ratio"), std::string::npos);
  EXPECT_THROW(DiscreteController(map, map.descriptors, {NodeId(0)}, bad), Error);
}

TEST(GoalDistances, OneSearchFromTheGoalSet) {
  // Two frames of three nodes; inter edges 0-3 and 2-5; intra chains.
  TopologicalMap map = ChainMap(2, 3);
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra), MakeEdge(NodeId(1), NodeId(2), EdgeType::kIntra),
               MakeEdge(NodeId(3), NodeId(4), EdgeType::kIntra), MakeEdge(NodeId(4), NodeId(5), EdgeType::kIntra),
               MakeEdge(NodeId(0), NodeId(3), EdgeType::kInter, 0.99f)};
  const Planner planner(map, PlanMode::kIntraDt);
  const GoalDistances d(planner, {NodeId(5)});
  EXPECT_EQ(d.At(NodeId(5)), 0);
  EXPECT_EQ(d.At(NodeId(4)), 1);
  EXPECT_EQ(d.At(NodeId(3)), 2);
  EXPECT_EQ(d.At(NodeId(0)), 2);  // inter edge costs nothing
  EXPECT_EQ(d.At(NodeId(2)), 4);
  EXPECT_EQ(d.MaxFinite(), 4);
  EXPECT_DOUBLE_EQ(d.Normalized(NodeId(4)), 0.25);
  EXPECT_THROW(GoalDistances(planner, {}), Error);
}

TEST(PlanningGraph, RetriangulatingKeepsObjectsJoinedAcrossRemovedStuff) {
  // Frame 0: objects 0 (left) and 1 (right) on a line with stuff 2 between
  // them, and stuff 3 below: Delaunay joins 0-2, 2-1, 0-3, 2-3, 1-3, never
  // 0-1. Frame 1: object 4, inter edges to object 0 and to stuff 2.
  TopologicalMap map = ChainMap(2, 1);
  map.nodes.clear();
  map.segments.clear();
  const float xy[5][2] = {{10, 40}, {90, 40}, {50, 40}, {50, 70}, {50, 40}};
  for (std::uint32_t n = 0; n < 5; ++n) {
    map.nodes.push_back({NodeId(n), FrameId(n < 4 ? 0 : 1), n < 4 ? n : 0, xy[n][0], xy[n][1]});
    map.segments.push_back(Seg(50, 800));
  }
  map.descriptors = OneHot({0, 1, 2, 3, 4});
  map.edges = BuildIntraEdges(map, IntraMode::kDelaunay);
  map.edges.push_back(MakeEdge(NodeId(0), NodeId(4), EdgeType::kInter, 0.99f));
  map.edges.push_back(MakeEdge(NodeId(2), NodeId(4), EdgeType::kInter, 0.99f));
  auto has = [](const TopologicalMap& g, int a, int b, EdgeType type) {
    for (const Edge& e : g.edges)
      if (e.source.value == static_cast<std::uint32_t>(a) && e.target.value == static_cast<std::uint32_t>(b) &&
          e.type == type)
        return true;
    return false;
  };
  ASSERT_FALSE(has(map, 0, 1, EdgeType::kIntra));
  ASSERT_TRUE(has(map, 0, 2, EdgeType::kIntra));
  const std::vector<bool> stuff = {false, false, true, true, false};
  for (bool retriangulate : {false, true}) {
    const TopologicalMap g = PlanningGraphWithout(map, stuff, retriangulate);
    EXPECT_EQ(g.NumNodes(), map.NumNodes());
    for (const Edge& e : g.edges) EXPECT_FALSE(stuff[e.source.value] || stuff[e.target.value]);
    EXPECT_TRUE(has(g, 0, 4, EdgeType::kInter));
    EXPECT_EQ(has(g, 0, 1, EdgeType::kIntra), retriangulate);
    const Planner planner(g, PlanMode::kIntraDt);
    const GoalDistances d(planner, {NodeId(1)});
    if (retriangulate) {
      EXPECT_EQ(d.At(NodeId(0)), 1);
      EXPECT_EQ(d.At(NodeId(4)), 1);  // through the inter edge to 0, free
    } else {
      EXPECT_FALSE(d.Reachable(NodeId(0)));  // cut off by the stuff
    }
    EXPECT_FALSE(d.Reachable(NodeId(2)));
  }
  EXPECT_THROW(PlanningGraphWithout(map, {false}, true), Error);
}

TEST(ContinuousController, WeightsOffsetsByPathLength) {
  // One frame of 4 nodes, path lengths 3, 1, 2, unreachable.
  const TopologicalMap map = ChainMap(1, 4);
  const GoalDistances d({3, 1, 2, Planner::kUnreachable});
  ContinuousOptions opt;
  opt.tau = 4;
  ContinuousController c(map, map.descriptors, d, opt);
  // Node 0 (far from the goal) right of centre, node 1 (near) left: the
  // weighted mean pulls left (omega > 0) although the offsets cancel.
  Command cmd = c.Step(Obs({{Seg(80, 100), 0}, {Seg(20, 100), 1}}));
  EXPECT_EQ(cmd.state, ControlState::kMove);
  ASSERT_EQ(cmd.matches.size(), 2u);
  EXPECT_GT(cmd.omega, 0);
  EXPECT_GT(cmd.v, 0);
  EXPECT_EQ(cmd.min_path_length, 1);
  EXPECT_NEAR(cmd.matches[0].weight, 1.0, 1e-9);            // l = l_max
  EXPECT_NEAR(cmd.matches[1].weight, std::exp(4.0), 1e-4);  // l = l_min
  // Mirrored: pulls right.
  cmd = c.Step(Obs({{Seg(20, 100), 0}, {Seg(80, 100), 1}}));
  EXPECT_LT(cmd.omega, 0);
  // Unreachable nodes and unmatched segments are ignored: one match -> search.
  cmd = c.Step(Obs({{Seg(80, 100), 3}, {Seg(20, 100), 2}, {Seg(50, 100), 7}}));
  EXPECT_EQ(cmd.state, ControlState::kSearch);
  EXPECT_EQ(cmd.v, 0);
  EXPECT_NE(cmd.omega, 0);
}

TEST(ContinuousController, GoalLockAndDone) {
  const TopologicalMap map = ChainMap(1, 4);
  const GoalDistances d({0, 1, 2, 3}, {NodeId(0)});
  ContinuousController c(map, map.descriptors, d);
  // The goal (l = 0) is seen small on the right, others on the left: with
  // goal_lock only the goal steers.
  Command cmd = c.Step(Obs({{Seg(70, 100), 0}, {Seg(10, 100), 1}, {Seg(5, 100), 2}}));
  EXPECT_EQ(cmd.state, ControlState::kMove);
  EXPECT_LT(cmd.omega, 0);
  EXPECT_FALSE(c.finished());
  // Large enough: done.
  cmd = c.Step(Obs({{Seg(50, 1000), 0}, {Seg(10, 100), 1}}));  // 12.5% of the image
  EXPECT_EQ(cmd.state, ControlState::kDone);
  EXPECT_EQ(cmd.v, 0);
  EXPECT_TRUE(c.finished());
}

TEST(ContinuousController, LocalizesToTheVotedFrameAndItsSubmap) {
  // 10 frames, node f of frame f of class f % 8: frames 1 and 9 alias.
  const TopologicalMap map = ChainMap(10, 1);
  std::vector<int> lengths(10);
  for (int i = 0; i < 10; ++i) lengths[i] = 9 - i;
  const GoalDistances d(lengths);
  ContinuousOptions opt;
  opt.submap_radius = 1;
  opt.track_radius = 2;
  ContinuousController c(map, map.descriptors, d, opt);
  Command cmd = c.Step(Obs({{Seg(40, 100), 4}, {Seg(60, 100), 5}}));
  ASSERT_TRUE(cmd.localized_frame);
  EXPECT_TRUE(cmd.localized_frame->value == 4 || cmd.localized_frame->value == 5);
  EXPECT_EQ(cmd.matches.size(), 2u);
  // Far from the previous frame: outside the tracking radius, not matched.
  cmd = c.Step(Obs({{Seg(40, 100), 0}, {Seg(60, 100), 1}}));
  EXPECT_EQ(cmd.state, ControlState::kSearch);
}

// Issue 26: two sessions of one 6-frame route, frame f of session 0 and
// frame 6 + f of session 1 seeing one place (node class f), but the place
// of frames 4 and 5 changed (session 1's frames 10, 11: classes 6, 7);
// cross-session edges join frames f and 6 + f for f < 4. The tracking
// window keeps to the localized frame's session (frame 5's window does not
// run into frame 6, session 1's first, another place); with session_links
// it also holds the other session's frames linked to it, and where both
// sessions saw the place the newer one's frame is taken.
TEST(ContinuousController, TracksWithinItsSessionAndMovesOnToTheNewerOne) {
  TopologicalMap map = ChainMap(12, 1);
  std::vector<int> ids = {0, 1, 2, 3, 4, 5, 0, 1, 2, 3, 6, 7};
  for (int f = 6; f < 12; ++f) map.frames[f].session = 1;
  map.descriptors = OneHot(ids);
  map.sessions = {Session{.id = NewSessionId()}, Session{.id = NewSessionId()}};
  for (std::uint32_t f = 0; f < 4; ++f) map.edges.push_back(MakeEdge(NodeId(f), NodeId(6 + f), EdgeType::kCrossSession, 1.f, 4));
  ASSERT_NO_THROW(map.Validate());
  const GoalDistances d(std::vector<int>(12, 1));
  ContinuousOptions opt;
  opt.submap_radius = 1;
  opt.track_radius = 2;
  for (const bool links : {false, true}) {
    SCOPED_TRACE(links ? "session_links" : "no session_links");
    opt.session_links = links;
    ContinuousController c(map, map.descriptors, d, opt);
    Command cmd = c.Step(Obs({{Seg(50, 100), 5}}));  // only frame 5 shows class 5
    ASSERT_TRUE(cmd.localized_frame);
    EXPECT_EQ(cmd.localized_frame->value, 5u);
    cmd = c.Step(Obs({{Seg(50, 100), 0}}));  // class 0: frames 0 and 6, both outside frame 5's window
    EXPECT_EQ(cmd.localized_frame->value, 5u);
    EXPECT_TRUE(cmd.matches.empty());
    cmd = c.Step(Obs({{Seg(40, 100), 3}, {Seg(60, 100), 4}}));  // frame 3 (and 9, linked to it), frame 4
    ASSERT_TRUE(cmd.localized_frame);
    if (links) {
      EXPECT_EQ(cmd.localized_frame->value, 9u);  // session 1's view of frame 3's place
    } else {
      EXPECT_TRUE(cmd.localized_frame->value == 3u || cmd.localized_frame->value == 4u) << cmd.localized_frame->value;
    }
  }
  // A single-session map localizes as before: frame 5's window runs on to frame 6.
  TopologicalMap one = map;
  for (Frame& f : one.frames) f.session = 0;
  one.sessions.clear();
  one.edges.clear();
  ContinuousController c(one, one.descriptors, d, opt);
  c.Step(Obs({{Seg(50, 100), 5}}));
  EXPECT_EQ(c.Step(Obs({{Seg(50, 100), 0}})).localized_frame->value, 6u);
}

// Hops flat at 2 along a track whose nodes 0..3 are 3..0 inter-image
// edges from its hop: advancing along it is progress only through the
// track steps; without them (or standing still) the stall turn comes.
TEST(ContinuousController, StallTurnCountsTrackStepsAsProgress) {
  const TopologicalMap map = ChainMap(1, 4);
  ContinuousOptions opt;
  opt.stall_steps = 2;
  auto at = [](int node) { return Obs({{Seg(40, 100), node}, {Seg(60, 100), node}}); };
  auto states = [&](const GoalDistances& d, const std::vector<int>& nodes) {
    ContinuousController c(map, map.descriptors, d, opt);
    std::vector<ControlState> out;
    for (int n : nodes) out.push_back(c.Step(at(n)).state);
    return out;
  };
  const std::vector<int> advancing = {0, 0, 1, 1, 2, 2, 3, 3};
  const GoalDistances with_steps({2, 2, 2, 2}, {}, {3, 2, 1, 0});
  for (ControlState s : states(with_steps, advancing)) EXPECT_EQ(s, ControlState::kMove);
  const GoalDistances hops_only({2, 2, 2, 2});
  for (const auto& flat : {states(hops_only, advancing), [&] {
         opt.stall_counts_track_steps = false;  // the steps are there but ignored
         return states(with_steps, advancing);
       }()}) {
    EXPECT_EQ(flat[2], ControlState::kMove);
    EXPECT_EQ(flat[3], ControlState::kSearch);  // 3 frames without progress > stall_steps
  }
  opt.stall_counts_track_steps = true;
  // Standing still on node 0: the turn comes, bounded by stall_steps frames.
  const auto still = states(with_steps, {0, 0, 0, 0, 0, 0, 0});
  EXPECT_EQ(still[2], ControlState::kMove);
  EXPECT_EQ(still[3], ControlState::kSearch);
  EXPECT_EQ(still[4], ControlState::kSearch);
  EXPECT_EQ(still[5], ControlState::kMove);  // the old best forgotten
  EXPECT_THROW(GoalDistances({2, 2}, {}, {1}), Error);
}

// ChainMap(frames) with node f of frame f joined to node f + 1 by an inter edge.
TopologicalMap LinkedChainMap(int frames) {
  TopologicalMap map = ChainMap(frames);
  for (int f = 0; f + 1 < frames; ++f)
    map.edges.push_back(MakeEdge(NodeId(f), NodeId(f + 1), EdgeType::kInter, 0.99f));
  return map;
}

// The goal's class seen large and centred while the rest of the view
// localizes five frames away: without the check that is "done" (a false
// match, as on the panoramas); with verify_frame_hops 1 it is refused.
TEST(DiscreteController, FrameCheckRefusesAFalseGoalMatch) {
  const TopologicalMap map = LinkedChainMap(6);
  DiscreteOptions opt;
  opt.done_frames = 1;
  const Observation elsewhere = Obs({{Seg(50, 1200), 0}, {Seg(20, 100), 5}, {Seg(80, 100), 5}});
  EXPECT_EQ(DiscreteController(map, map.descriptors, {NodeId(0)}, opt).Step(elsewhere).state, ControlState::kDone);
  opt.verify_frame_hops = 1;
  DiscreteController checked(map, map.descriptors, {NodeId(0)}, opt);
  EXPECT_EQ(checked.Step(elsewhere).state, ControlState::kLost);
  // The same goal match in a view that localizes one frame from the goal's.
  const Observation near_goal = Obs({{Seg(50, 1200), 0}, {Seg(20, 100), 1}, {Seg(80, 100), 1}});
  EXPECT_EQ(checked.Step(near_goal).state, ControlState::kDone);
  opt.verify_frame_hops = -2;
  std::string error;
  EXPECT_FALSE(opt.IsValid(&error));
  EXPECT_NE(error.find("verify_frame_hops"), std::string::npos);
  // done_frame_hops gates the done decision alone: the robot keeps tracking.
  opt.verify_frame_hops = -1;
  opt.done_frame_hops = 1;
  DiscreteController gated(map, map.descriptors, {NodeId(0)}, opt);
  EXPECT_EQ(gated.Step(elsewhere).state, ControlState::kTrack);
  EXPECT_EQ(gated.Step(near_goal).state, ControlState::kDone);
}

TEST(FrameNeighbours, HopsFollowInterImageEdges) {
  TopologicalMap map = LinkedChainMap(5);
  map.edges.push_back(MakeEdge(NodeId(0), NodeId(4), EdgeType::kInter, 0.99f));  // a closed loop
  map.edges.push_back(MakeEdge(NodeId(1), NodeId(1), EdgeType::kIntra));
  const auto neighbours = FrameNeighbours(map);
  ASSERT_EQ(neighbours.size(), 5u);
  EXPECT_EQ(neighbours[0], (std::vector<std::uint32_t>{1, 4}));
  EXPECT_EQ(FrameHopsFrom(neighbours, FrameId(0), 1), (std::vector<int>{0, 1, -1, -1, 1}));
  EXPECT_EQ(FrameHopsFrom(neighbours, FrameId(0), 2), (std::vector<int>{0, 1, 2, 2, 1}));
}

// One frame of four nodes at x = 20, 50, 80, 50 (classes 0..3, 100 px wide).
TopologicalMap RowMap() {
  TopologicalMap map = ChainMap(1, 4);
  const float xs[] = {20, 50, 80, 50};
  for (int i = 0; i < 4; ++i) {
    map.nodes[i].x = xs[i];
    map.segments[i] = Seg(xs[i], 800);
  }
  return map;
}

TEST(AlignFrame, TheShiftMostMutualMatchesAgreeOn) {
  const TopologicalMap map = RowMap();
  // Classes 0..2 seen 10 px (0.2 half widths) right, class 3 far left (a
  // false match), class 7 not in the frame.
  const Observation obs = Obs({{Seg(30, 800), 0}, {Seg(60, 800), 1}, {Seg(90, 800), 2}, {Seg(10, 800), 3},
                               {Seg(50, 800), 7}});
  const FrameAlignment a = AlignFrame(map, map.descriptors, obs, FrameId(0), 0.9f);
  EXPECT_EQ(a.matches, 3);
  EXPECT_NEAR(a.shift, 0.2, 1e-6);
  // Two observed segments of class 1: only the node's best one is mutual.
  const Observation twice = Obs({{Seg(60, 800), 1}, {Seg(70, 800), 1}});
  EXPECT_EQ(AlignFrame(map, map.descriptors, twice, FrameId(0), 0.9f).matches, 1);
  EXPECT_EQ(AlignFrame(map, map.descriptors, Obs({{Seg(50, 800), 7}}), FrameId(0), 0.9f).matches, 0);
}

// Stuff (floor, ceiling, walls) sits at the same place in every view: its
// matches agree on no shift and outvote the objects unless left out.
TEST(AlignFrame, ExcludedNodesTakeNoPart) {
  TopologicalMap map = ChainMap(1, 5);
  const float xs[] = {20, 80, 30, 50, 70};  // nodes 0, 1: objects; 2, 3, 4: stuff
  for (int i = 0; i < 5; ++i) {
    map.nodes[i].x = xs[i];
    map.segments[i] = Seg(xs[i], 800);
  }
  // The view turned: objects 10 px (0.2 half widths) right, stuff where it was.
  const Observation obs = Obs({{Seg(30, 800), 0}, {Seg(90, 800), 1}, {Seg(30, 800), 2}, {Seg(50, 800), 3},
                               {Seg(70, 800), 4}});
  FrameAlignment a = AlignFrame(map, map.descriptors, obs, FrameId(0), 0.9f);
  EXPECT_EQ(a.matches, 3);
  EXPECT_NEAR(a.shift, 0.0, 1e-6);
  const std::vector<bool> stuff = {false, false, true, true, true};
  a = AlignFrame(map, map.descriptors, obs, FrameId(0), 0.9f, kAlignTolerance, &stuff);
  EXPECT_EQ(a.matches, 2);
  EXPECT_NEAR(a.shift, 0.2, 1e-6);
}

// The goal (node 1, centred in its frame) is matched by a segment 20 px
// right of centre (a neighbour or a different cut of it) while its frame's
// other nodes sit where they were: by the segment, turn; by the frame, done.
TEST(DiscreteController, FinalApproachByTheGoalFrame) {
  const TopologicalMap map = RowMap();
  DiscreteOptions opt;
  opt.done_frames = 1;
  opt.done_max_offset = 0.05;
  opt.done_area_ratio = 0.7;  // as eval yaw: areas do not grow when turning
  const Observation obs = Obs({{Seg(20, 800), 0}, {Seg(70, 800), 1}, {Seg(80, 800), 2}});
  Command cmd = DiscreteController(map, map.descriptors, {NodeId(1)}, opt).Step(obs);
  EXPECT_EQ(cmd.state, ControlState::kTrack);
  EXPECT_LT(cmd.omega, 0);
  opt.goal_align_min_matches = 2;
  cmd = DiscreteController(map, map.descriptors, {NodeId(1)}, opt).Step(obs);
  EXPECT_EQ(cmd.state, ControlState::kDone);
  ASSERT_EQ(cmd.matches.size(), 1u);
  EXPECT_NEAR(cmd.matches[0].offset, 0.0, 1e-6);
}

TEST(ContinuousController, GoalByItsFrameSteersAndStops) {
  const TopologicalMap map = RowMap();
  const GoalDistances d({1, 0, 1, 1}, {NodeId(1)});
  ContinuousOptions opt;
  opt.goal_max_offset = 0.05;
  opt.goal_align_min_matches = 2;
  ContinuousController c(map, map.descriptors, d, opt);
  // The goal's frame 20 px left of where it was, the goal itself unseen:
  // turn left towards where it must be (x = 30).
  Command cmd = c.Step(Obs({{Seg(0, 800), 0}, {Seg(60, 800), 2}}));
  EXPECT_EQ(cmd.state, ControlState::kMove);
  EXPECT_GT(cmd.omega, 0);
  // Aligned: done, although no segment of the goal is matched.
  cmd = c.Step(Obs({{Seg(20, 800), 0}, {Seg(80, 800), 2}}));
  EXPECT_EQ(cmd.state, ControlState::kDone);
  // One agreeing match is not evidence enough: the old path (search).
  ContinuousController weak(map, map.descriptors, d, opt);
  EXPECT_EQ(weak.Step(Obs({{Seg(20, 800), 0}})).state, ControlState::kSearch);
}

// The goal frame aligned, but the view localizes two frames away: with
// goal_align_frame_hops 0 the alignment is not trusted (no done).
TEST(ContinuousController, GoalFrameAlignmentOnlyNearTheLocalizedFrame) {
  TopologicalMap map = ChainMap(3, 2);
  map.edges = {MakeEdge(NodeId(0), NodeId(2), EdgeType::kInter, 0.99f),
               MakeEdge(NodeId(2), NodeId(4), EdgeType::kInter, 0.99f)};
  const GoalDistances d({0, 1, 1, 1, 1, 1}, {NodeId(0)});
  ContinuousOptions opt;
  opt.goal_max_offset = 0.05;
  opt.goal_align_min_matches = 2;
  const Observation obs = Obs({{Seg(50, 800), 0}, {Seg(50, 800), 1}, {Seg(30, 100), 4}, {Seg(60, 100), 4},
                               {Seg(70, 100), 5}});
  EXPECT_EQ(ContinuousController(map, map.descriptors, d, opt).Step(obs).state, ControlState::kDone);
  opt.goal_align_frame_hops = 0;
  EXPECT_EQ(ContinuousController(map, map.descriptors, d, opt).Step(obs).state, ControlState::kMove);
  opt.goal_align_frame_hops = -2;
  std::string error;
  EXPECT_FALSE(opt.IsValid(&error));
  EXPECT_NE(error.find("goal_align_frame_hops"), std::string::npos);
}

// Three frames of one turn: objects of classes 0..3, each frame's content
// 10 px (0.2 half widths) left of the one before. Node 4f + k is class k
// in frame f; the goal (class 0) is 20 px right of centre in frame 0 and
// centred in frame 2. Each descriptor also carries a small tag of its frame,
// so a view of frame 2 matches frame 2 best. Inter edges: the goal's true
// track 0-4-8, and a false Eq. 1 edge 0-7 (class 3, 30 px off where the
// shift puts the goal) that continues consistently 7-11.
TopologicalMap TurnMap(bool newcomer = false) {
  TopologicalMap map;
  const float x0[] = {70, 90, 30, 50, 105};  // class 4 (descriptor dimension 7) only with `newcomer`
  std::vector<std::vector<float>> rows;
  std::vector<std::uint32_t> goal_track, false_track;
  for (int f = 0; f < 3; ++f) {
    map.frames.push_back({FrameId(f), "", kImage.width, kImage.height});
    const int classes = newcomer && f > 0 ? 5 : 4;  // the newcomer enters from the right in frame 1
    for (int k = 0; k < classes; ++k) {
      const auto n = static_cast<std::uint32_t>(map.nodes.size());
      const float x = x0[k] - 10.f * f;
      map.nodes.push_back({NodeId(n), FrameId(f), static_cast<std::uint32_t>(k), x, 40.f});
      map.segments.push_back(Seg(x, 800));
      std::vector<float> d(kDim, 0.f);
      d[k == 4 ? 7 : k] = 1.f;
      d[4 + f] = 0.1f;
      rows.push_back(d);
      if (k == 0) goal_track.push_back(n);
      if (k == 3 && f > 0) false_track.push_back(n);
    }
  }
  map.descriptors = Matrix::Zero(static_cast<Eigen::Index>(rows.size()), kDim);
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int j = 0; j < kDim; ++j) map.descriptors(static_cast<Eigen::Index>(i), j) = rows[i][j];
  map.descriptors.rowwise().normalize();
  map.edges = {MakeEdge(NodeId(goal_track[0]), NodeId(goal_track[1]), EdgeType::kInter, 0.99f),
               MakeEdge(NodeId(goal_track[1]), NodeId(goal_track[2]), EdgeType::kInter, 0.99f),
               MakeEdge(NodeId(goal_track[0]), NodeId(false_track[0]), EdgeType::kInter, 0.99f),
               MakeEdge(NodeId(false_track[0]), NodeId(false_track[1]), EdgeType::kInter, 0.99f)};
  return map;
}

TEST(AlignFrames, TheShiftBetweenTwoMapFrames) {
  const TopologicalMap map = TurnMap();
  FrameAlignment a = AlignFrames(map, map.descriptors, FrameId(0), FrameId(1), 0.9f);
  EXPECT_EQ(a.matches, 4);
  EXPECT_NEAR(a.shift, -0.2, 1e-6);
  a = AlignFrames(map, map.descriptors, FrameId(2), FrameId(0), 0.9f);
  EXPECT_EQ(a.matches, 4);
  EXPECT_NEAR(a.shift, 0.4, 1e-6);
  const std::vector<bool> stuff = {false, false, false, true, false, false, false, true, false, false, false, true};
  EXPECT_EQ(AlignFrames(map, map.descriptors, FrameId(0), FrameId(1), 0.9f, kAlignTolerance, &stuff).matches, 3);
  EXPECT_EQ(AlignFrames(map, map.descriptors, FrameId(0), FrameId(9), 0.9f).matches, 0);
}

std::vector<std::uint32_t> ViewNodes(const std::vector<GoalView>& views) {
  std::vector<std::uint32_t> out;
  for (const GoalView& v : views) out.push_back(v.node.value);
  return out;
}

TEST(GoalViews, FollowTheTrackWhereTheFramesShiftConfirmsIt) {
  TopologicalMap map = TurnMap();
  std::vector<GoalView> views = GoalViews(map, map.descriptors, {NodeId(0)}, 0.9f, 3);
  // Not 7 (a false edge), nor 11 behind it; the goal's point carried along.
  ASSERT_EQ(ViewNodes(views), (std::vector<std::uint32_t>{0, 4, 8}));
  EXPECT_NEAR(views[0].offset, 0.4, 1e-6);
  EXPECT_NEAR(views[1].offset, 0.2, 1e-6);
  EXPECT_NEAR(views[2].offset, 0.0, 1e-6);
  // Frames that align on fewer matches than asked confirm nothing.
  EXPECT_EQ(ViewNodes(GoalViews(map, map.descriptors, {NodeId(0)}, 0.9f, 5)), std::vector<std::uint32_t>{0});
  // An excluded node is never a view.
  std::vector<bool> stuff(12, false);
  stuff[4] = true;
  EXPECT_EQ(ViewNodes(GoalViews(map, map.descriptors, {NodeId(0)}, 0.9f, 3, kAlignTolerance, &stuff)),
            std::vector<std::uint32_t>{0});
  // The point is carried, not the last centroid: a track whose segments
  // each sit 8 px further right than the frame's other objects say drifts
  // onto a neighbour. At tolerance 0.2 each step passes from the last
  // centroid (0.12 off it plus the shift), but the second is 0.24 from
  // the carried point.
  map.nodes[4].x += 8;
  map.nodes[8].x += 16;
  EXPECT_EQ(ViewNodes(GoalViews(map, map.descriptors, {NodeId(0)}, 0.9f, 3, 0.2)),
            (std::vector<std::uint32_t>{0, 4}));
}

// Facing the goal, the view localizes to frame 2, two frame hops from the
// goal's own frame, whose alignment is then not trusted: the goal is never
// said reached. Its verified view in frame 2 places it: done.
TEST(ContinuousController, GoalViewsPlaceTheGoalFromTheFrameNearTheView) {
  const TopologicalMap map = TurnMap();
  std::vector<int> lengths(12, 1);
  for (int n : {0, 4, 8, 7, 11}) lengths[n] = 0;
  const GoalDistances d(lengths, {NodeId(0)});
  ContinuousOptions opt;
  opt.goal_max_offset = 0.05;
  opt.goal_align_min_matches = 3;
  opt.goal_align_frame_hops = 0;
  Observation obs = Obs({{Seg(50, 800), 0}, {Seg(70, 800), 1}, {Seg(10, 800), 2}, {Seg(30, 800), 3}});
  obs.descriptors = map.descriptors.middleRows(8, 4);  // frame 2 as the map saw it
  ContinuousController without(map, map.descriptors, d, opt);
  Command cmd = without.Step(obs);
  EXPECT_EQ(cmd.localized_frame, FrameId(2));
  EXPECT_NE(cmd.state, ControlState::kDone);
  opt.goal_align_views = true;
  ContinuousController with(map, map.descriptors, d, opt);
  EXPECT_EQ(with.Step(obs).state, ControlState::kDone);
  // Turned so that the false chain's node 11 is centred: not done.
  obs.segments = {Seg(70, 800), Seg(90, 800), Seg(30, 800), Seg(50, 800)};
  ContinuousController turned(map, map.descriptors, d, opt);
  cmd = turned.Step(obs);
  EXPECT_EQ(cmd.state, ControlState::kMove);
  EXPECT_LT(cmd.omega, 0);  // turn right, towards the goal 20 px right
}

// The final approach: the goal (class 0, node 0, 20 px right of centre in
// frame 0) is matched by a segment 10 px right of where it is (another cut
// of it); the view shows frame 2, where an object that frame 0 lacks has
// entered and the one on the left has gone. Frame 0 aligns on 2 matches,
// too few, so the segment steers (10 px off: keep turning); the goal's view
// in frame 2 aligns on 3, and places the goal at the centre: done.
TEST(DiscreteController, FinalApproachByTheGoalsVerifiedViews) {
  const TopologicalMap map = TurnMap(/*newcomer=*/true);
  DiscreteOptions opt;
  opt.done_frames = 1;
  opt.done_max_offset = 0.05;
  opt.done_area_ratio = 0.7;
  opt.goal_align_min_matches = 3;
  Observation obs = Obs({{Seg(60, 800), 0}, {Seg(70, 800), 1}, {Seg(30, 800), 3}, {Seg(85, 800), 4}});
  const int seen[] = {9, 10, 12, 13};  // frame 2's nodes of classes 0, 1, 3, 4
  obs.descriptors = Matrix(4, kDim);
  for (int r = 0; r < 4; ++r) obs.descriptors.row(r) = map.descriptors.row(seen[r]);
  Command cmd = DiscreteController(map, map.descriptors, {NodeId(0)}, opt).Step(obs);
  EXPECT_EQ(cmd.state, ControlState::kTrack);
  ASSERT_EQ(cmd.matches.size(), 1u);
  EXPECT_NEAR(cmd.matches[0].offset, 0.2, 1e-6);
  opt.goal_align_views = true;
  cmd = DiscreteController(map, map.descriptors, {NodeId(0)}, opt).Step(obs);
  EXPECT_EQ(cmd.state, ControlState::kDone);
  ASSERT_EQ(cmd.matches.size(), 1u);
  EXPECT_NEAR(cmd.matches[0].offset, 0.0, 1e-6);
}

}  // namespace
}  // namespace robohop::navigation
