// Stale marks on small hand-made multi-session maps: a node of an older
// frame that verified frames of a newer session show in view but never link
// is marked; out of view, stuff, unverified pairs, too few pairs or a link
// keep it; a later re-observation clears the mark.
#include "robohop/sessions/stale.h"

#include <gtest/gtest.h>

#include <cmath>

#include "robohop/core/error.h"

namespace robohop::sessions {
namespace {

constexpr int kSize = 100;  // frames are 100 x 100 px

// Appends a frame of `session` with nodes at the given x (pixels) and areas.
void AddFrame(TopologicalMap& map, std::uint32_t session, std::vector<float> xs,
              std::vector<std::int64_t> areas = {}) {
  const FrameId f(static_cast<std::uint32_t>(map.frames.size()));
  map.frames.push_back({f, "", kSize, kSize, session});
  for (std::size_t i = 0; i < xs.size(); ++i) {
    map.nodes.push_back({NodeId(static_cast<std::uint32_t>(map.nodes.size())), f, std::uint32_t(i), xs[i], 50.f});
    Segment s;
    s.area = areas.empty() ? 100 : areas[i];
    s.centroid_x = xs[i];
    s.centroid_y = 50.f;
    map.segments.push_back(s);
  }
}

FramePairLink Pair(std::uint32_t a, std::uint32_t b, bool verified = true) {
  FramePairLink p;
  p.a = FrameId(a);
  p.b = FrameId(b);
  p.verified = verified;
  return p;
}

void Link(TopologicalMap& map, std::uint32_t a, std::uint32_t b) {
  map.edges.push_back(MakeEdge(NodeId(a), NodeId(b), EdgeType::kCrossSession, 0.9f, 8));
}

void Finish(TopologicalMap& map, std::size_t sessions) {
  map.descriptors = Matrix::Zero(static_cast<Eigen::Index>(map.NumNodes()), 4);
  map.sessions.clear();
  for (std::size_t s = 0; s < sessions; ++s) map.sessions.push_back(Session{.id = NewSessionId()});
  map.Validate();
}

// Session 0: frame 0 (nodes 0-3: x 20, 50, 80 and a floor of half the
// frame), frame 1 (nodes 4, 5). Session 1: frames 2 and 3 (nodes 6, 7 and
// 8, 9 at x 30, 60): the place of frame 0 seen 0.2 half widths to the
// right; nodes 0 and 1 re-observed in both, node 2 (carried to 0.8) not.
TopologicalMap TwoSessions() {
  TopologicalMap map;
  AddFrame(map, 0, {20, 50, 80, 50}, {100, 100, 100, 5000});
  AddFrame(map, 0, {30, 70});
  AddFrame(map, 1, {30, 60});
  AddFrame(map, 1, {30, 60});
  Link(map, 0, 6), Link(map, 0, 8), Link(map, 1, 7), Link(map, 1, 9);
  Finish(map, 2);
  return map;
}

const std::vector<FramePairLink> kPairs = {Pair(0, 2), Pair(0, 3), Pair(1, 2, false)};

TEST(Stale, ANodeInViewOfVerifiedFramesThatNeverLinkIsMarked) {
  TopologicalMap map = TwoSessions();
  const StaleReport r = MarkStale(map, 1, kPairs, StaleOptions{});
  ASSERT_EQ(map.stale_nodes.size(), 1u);
  EXPECT_EQ(map.stale_nodes[0].node, NodeId(2));
  EXPECT_EQ(map.stale_nodes[0].last_seen_session, 0u);
  EXPECT_EQ(map.stale_nodes[0].stale_in_session, 1u);
  EXPECT_NO_THROW(map.Validate());
  EXPECT_EQ(r.pairs, 2u);       // the unverified pair takes no part
  EXPECT_EQ(r.frames, 1u);
  EXPECT_EQ(r.nodes_in_view, 3u);  // the floor is stuff
  EXPECT_EQ(r.marked, 1u);
  // Frame 1's nodes: only in an unverified pair.
  EXPECT_EQ(map.StaleMark(NodeId(4)), nullptr);
}

TEST(Stale, TooFewPairsOutOfViewOrStuffAreNotMarked) {
  {
    TopologicalMap map = TwoSessions();
    StaleOptions o;
    o.min_verified_pairs = 3;
    EXPECT_EQ(MarkStale(map, 1, kPairs, o).marked, 0u);
    EXPECT_TRUE(map.stale_nodes.empty());
  }
  {
    TopologicalMap map = TwoSessions();
    StaleOptions o;
    o.min_verified_pairs = 1;
    EXPECT_EQ(MarkStale(map, 1, std::vector<FramePairLink>{Pair(0, 2)}, o).marked, 1u);  // one view is enough at 1
  }
  {
    TopologicalMap map = TwoSessions();
    StaleOptions o;
    o.margin = 0.25;  // node 2 lands at 0.8 half widths: outside
    EXPECT_EQ(MarkStale(map, 1, kPairs, o).marked, 0u);
  }
  {
    TopologicalMap map = TwoSessions();
    StaleOptions o;
    o.max_area_fraction = 0.6;  // the floor counts now, and the newer frames do not show it
    MarkStale(map, 1, kPairs, o);
    ASSERT_EQ(map.stale_nodes.size(), 2u);
    EXPECT_EQ(map.stale_nodes[1].node, NodeId(3));
  }
}

// An unchanged place: node 2 is not linked (its match fell below the link
// threshold), but a node of the newer frames at its carried place looks
// like it (h^0 similarity 0.9): nothing is marked. Only with the
// re-observation check off (reobserved_similarity 1), or with the like node
// elsewhere in the frame, is it marked.
TEST(Stale, AnUnchangedPlaceWhoseNodeMatchedBelowTheLinkThresholdGivesNoMarks) {
  auto with_like = [](float x_in_newer) {
    TopologicalMap map;
    AddFrame(map, 0, {20, 50, 80});  // nodes 0-2
    AddFrame(map, 1, {30, 60, x_in_newer});  // nodes 3-5
    AddFrame(map, 1, {30, 60, x_in_newer});  // nodes 6-8
    Link(map, 0, 3), Link(map, 0, 6), Link(map, 1, 4), Link(map, 1, 7);
    Finish(map, 2);
    map.descriptors(2, 0) = 1.f;  // node 2 and its look-alikes 5 and 8
    map.descriptors(5, 0) = 0.9f, map.descriptors(5, 1) = std::sqrt(1 - 0.81f);
    map.descriptors(8, 0) = 0.9f, map.descriptors(8, 1) = std::sqrt(1 - 0.81f);
    return map;
  };
  const std::vector<FramePairLink> pairs = {Pair(0, 1), Pair(0, 2)};
  {
    TopologicalMap map = with_like(90);  // node 2 (x 80) is carried to x 90: the look-alike is there
    const StaleReport r = MarkStale(map, 1, pairs, StaleOptions{});
    EXPECT_EQ(r.nodes_in_view, 3u);
    EXPECT_EQ(r.marked, 0u);
    EXPECT_EQ(r.like_seen, 1u);
    EXPECT_TRUE(map.stale_nodes.empty());
  }
  {
    TopologicalMap map = with_like(90);
    StaleOptions off;
    off.reobserved_similarity = 1;
    EXPECT_EQ(MarkStale(map, 1, pairs, off).marked, 1u);
    ASSERT_EQ(map.stale_nodes.size(), 1u);
    EXPECT_EQ(map.stale_nodes[0].node, NodeId(2));
  }
  {
    TopologicalMap map = with_like(5);  // the look-alike stands far from node 2's place (0.85 half widths off)
    EXPECT_EQ(MarkStale(map, 1, pairs, StaleOptions{}).marked, 1u);
  }
}

// Three sessions: node 2 of session 0 re-observed by session 1 (linked to
// node 10), then session 2 shows its place without it: last seen in 1. A
// node marked before that session 2 re-observes loses its mark.
TEST(Stale, LastSeenIsTheNewestEarlierSessionAndAReobservationClearsAMark) {
  TopologicalMap map;
  AddFrame(map, 0, {20, 50, 80});        // nodes 0-2
  AddFrame(map, 1, {30, 60, 90});        // nodes 3-5
  AddFrame(map, 2, {30, 60});            // nodes 6, 7
  AddFrame(map, 2, {30, 60});            // nodes 8, 9
  Link(map, 2, 5);                       // session 1 saw node 2
  Link(map, 0, 6), Link(map, 0, 8), Link(map, 1, 7), Link(map, 1, 9);
  Link(map, 3, 6), Link(map, 3, 8), Link(map, 4, 7), Link(map, 4, 9);
  Finish(map, 3);
  map.stale_nodes = {StaleNode{NodeId(3), 0, 1}};  // marked by an earlier merge
  // Node 3 came back: linked to session 2 now.
  const StaleReport r = MarkStale(map, 2, std::vector<FramePairLink>{Pair(0, 2), Pair(0, 3), Pair(1, 2), Pair(1, 3)}, StaleOptions{});
  EXPECT_EQ(r.cleared, 1u);
  EXPECT_EQ(map.StaleMark(NodeId(3)), nullptr);
  const StaleNode* two = map.StaleMark(NodeId(2));
  ASSERT_NE(two, nullptr);
  EXPECT_EQ(two->last_seen_session, 1u);
  EXPECT_EQ(two->stale_in_session, 2u);
  // Node 5 (x 90; frame 1's shift to session 2 is 0) lies at 0.8: in view,
  // and linked to no node of session 2; last seen in its own session.
  ASSERT_NE(map.StaleMark(NodeId(5)), nullptr);
  EXPECT_EQ(map.StaleMark(NodeId(5))->last_seen_session, 1u);
  EXPECT_NO_THROW(map.Validate());
}

TEST(Stale, BadOptionsAndSessionsAreRefusedNamingThem) {
  TopologicalMap map = TwoSessions();
  StaleOptions o;
  o.min_verified_pairs = 0;
  try {
    MarkStale(map, 1, kPairs, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("min_verified_pairs"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MarkStale(map, 2, kPairs), Error);
  // Session 0 has no earlier session: nothing to mark.
  EXPECT_EQ(MarkStale(map, 0, kPairs).marked, 0u);
}

}  // namespace
}  // namespace robohop::sessions
