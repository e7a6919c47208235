// The Navigator: setup, the per-frame loop of both controllers and the
// safety stops, on hand-made maps (one-hot descriptors) and on a classical
// map of the demo sequence (images in, commands out).
#include "robohop/navigation/navigator.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/localization/localizer.h"
#include "robohop/navigation/test_observations.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/sessions/merged_demo.h"
#include "robohop/simulation/demo_sequence.h"

namespace robohop::navigation {
namespace {

using namespace testing;  // Seg, OneHot, Obs, kDim, kImage (test_observations.h)

// `frames` frames of two nodes each (classes 2f and 2f + 1, mod 8), joined
// by an intra edge; with `linked`, node 2f + 1 and node 2f + 2 by an inter
// edge (a chain from node 0 to the last).
std::shared_ptr<const TopologicalMap> Chain(int frames, bool linked) {
  auto map = std::make_shared<TopologicalMap>();
  std::vector<int> ids;
  for (int f = 0; f < frames; ++f) {
    map->frames.push_back({FrameId(static_cast<std::uint32_t>(f)), "", kImage.width, kImage.height});
    for (int k = 0; k < 2; ++k) {
      const auto n = static_cast<std::uint32_t>(map->nodes.size());
      map->nodes.push_back({NodeId(n), FrameId(static_cast<std::uint32_t>(f)), static_cast<std::uint32_t>(k),
                            50.f, 40.f});
      map->segments.push_back(Seg(50, 400));
      ids.push_back(static_cast<int>(n) % kDim);
    }
    const auto a = static_cast<std::uint32_t>(2 * f);
    map->edges.push_back(MakeEdge(NodeId(a), NodeId(a + 1), EdgeType::kIntra));
    if (linked && f + 1 < frames) map->edges.push_back(MakeEdge(NodeId(a + 1), NodeId(a + 2), EdgeType::kInter, 1.f));
  }
  map->descriptors = OneHot(ids);
  return map;
}

std::shared_ptr<const NavigationMap> NavMap(std::shared_ptr<const TopologicalMap> map) {
  NavigationMapOptions o;
  o.layers = 0;  // the one-hot rows as they are
  return NavigationMap::Create(std::move(map), o);
}

void ExpectZero(const NavigationStep& s) {
  EXPECT_EQ(s.command.v, 0);
  EXPECT_EQ(s.command.omega, 0);
  EXPECT_TRUE(s.Final());
}

TEST(NavigatorOptions, DefaultsAreValidAndBadValuesNamed) {
  std::string error;
  EXPECT_TRUE(NavigatorOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(NavigationMapOptions{}.IsValid(&error)) << error;
  NavigatorOptions o;
  o.max_unlocalized_steps = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_unlocalized_steps"), std::string::npos) << error;
  o = NavigatorOptions{};
  o.start_threshold = 2.f;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("start_threshold"), std::string::npos) << error;
  NavigationMapOptions m;
  m.layers = 9;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_THROW(NavigationMap::Create(Chain(2, true), m), Error);
  EXPECT_THROW(ParseControllerMode("sideways"), Error);
  EXPECT_EQ(ParseControllerMode("discrete"), ControllerMode::kDiscrete);
}

TEST(NavigatorOptions, SetByNameWholeNumbersFlagsAndErrorsNamed) {
  NavigatorOptions o;
  SetNavigatorOption(o, "continuous.tau", 2.5);
  SetNavigatorOption(o, "discrete.done_frames", 4);
  SetNavigatorOption(o, "continuous.goal_align_views", 1);
  SetNavigatorOption(o, "navigator.done_at_closest_goal_view", 0);
  SetNavigatorOption(o, "navigator.start_threshold", 0.8);
  EXPECT_EQ(o.continuous.tau, 2.5);
  EXPECT_EQ(o.discrete.done_frames, 4);
  EXPECT_TRUE(o.continuous.goal_align_views);
  EXPECT_FALSE(o.done_at_closest_goal_view);
  ASSERT_TRUE(o.start_threshold.has_value());
  EXPECT_FLOAT_EQ(*o.start_threshold, 0.8f);
  auto message = [&](const std::string& name, double x) {
    try {
      SetNavigatorOption(o, name, x);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("discrete.done_frames", 2.5).find("discrete.done_frames: an integer"), std::string::npos);
  EXPECT_NE(message("continuous.goal_lock", 2).find("continuous.goal_lock: 0 or 1"), std::string::npos);
  EXPECT_NE(message("continuous.speeed", 1).find("unknown controller option 'continuous.speeed'"), std::string::npos);
  EXPECT_NE(message("continuous.gain", std::nan("")).find("continuous.gain: not a finite"), std::string::npos);
  EXPECT_EQ(o.discrete.done_frames, 4);  // a refused value changes nothing
  // Every listed name is settable, and the list is sorted.
  const std::vector<std::string> names = NavigatorOptionNames();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const std::string& name : names) EXPECT_NO_THROW(SetNavigatorOption(o, name, 1)) << name;
}

TEST(Navigator, IdleWithoutAGoalAndGoalChecked) {
  Navigator n(NavMap(Chain(3, true)));
  const NavigationStep s = n.Step(Obs({{Seg(50, 400), 0}}));
  EXPECT_EQ(s.command.state, ControlState::kIdle);
  EXPECT_EQ(s.reason, StopReason::kNoGoal);
  ExpectZero(s);
  EXPECT_THROW(n.SetGoal({}), Error);
  EXPECT_THROW(n.SetGoal({NodeId(6)}), Error);  // the map has nodes 0..5
  EXPECT_EQ(n.goal_distances(), nullptr);
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Navigator, UnreachableGoalRefusedOrAcceptedAndStopsAtOnce) {
  // Frames not linked: node 5 (frame 2) is reachable only from node 4.
  Navigator n(NavMap(Chain(3, false)));
  const std::string m = ErrorOf([&] { n.SetGoal({NodeId(4), NodeId(5)}); });
  EXPECT_NE(m.find("no map node reaches the goal"), std::string::npos) << m;
  EXPECT_NE(m.find("goal node 4 (frame 2, segment 0)"), std::string::npos) << m;
  EXPECT_NE(m.find("is not stuff"), std::string::npos) << m;
  EXPECT_TRUE(n.goals().empty());
  // Accepted (evaluations): every step fails at once.
  n.SetGoal({NodeId(4), NodeId(5)}, UnreachableGoal::kAccept);
  const NavigationStep s = n.Step(Obs({{Seg(50, 400), 0}}));
  EXPECT_EQ(s.command.state, ControlState::kFailed);
  EXPECT_EQ(s.reason, StopReason::kUnreachable);
  ExpectZero(s);
  // The same goal set on a linked map is reachable.
  Navigator linked(NavMap(Chain(3, true)));
  linked.SetGoal({NodeId(4), NodeId(5)});
  EXPECT_EQ(linked.Step(Obs({{Seg(50, 400), 0}})).reason, StopReason::kNone);
}

// Issue 24.2: a goal segment so large it is stuff is cut out of the
// planning graph; SetGoal refuses it at once, naming the node, its area,
// the rule and the option, and keeps the goal it had.
TEST(Navigator, StuffGoalRefusedNamingNodeAreaRuleAndOption) {
  auto chain = std::make_shared<TopologicalMap>(*Chain(3, true));
  chain->segments[5] = Seg(50, 936);  // 11.7% of the 100 x 80 frame
  for (const ControllerMode mode : {ControllerMode::kContinuous, ControllerMode::kDiscrete}) {
    NavigatorOptions o;
    o.mode = mode;
    Navigator n(NavMap(chain), o);
    ASSERT_TRUE(n.map().stuff()[5]);
    n.SetGoal({NodeId(4)});
    const std::string m = ErrorOf([&] { n.SetGoal({NodeId(5)}); });
    for (const char* part : {"goal node 5 (frame 2, segment 1)", "is stuff", "covers 11.7% of its frame",
                             "more than stuff_area_fraction 0.1", "--stuff-area-fraction", "~stuff_area_fraction"})
      EXPECT_NE(m.find(part), std::string::npos) << part << " in: " << m;
    ASSERT_EQ(n.goals().size(), 1u);  // the goal it had
    EXPECT_EQ(n.goals()[0], NodeId(4));
    EXPECT_FALSE(n.Step(Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}})).Final());
  }
  // Wide rather than large: the width rule and its option are named.
  chain->segments[5] = Seg(50, 100);
  chain->segments[5].bbox.width = 70;
  const std::string m = ErrorOf([&] { Navigator(NavMap(chain)).SetGoal({NodeId(5)}); });
  EXPECT_NE(m.find("spans 70.0% of its frame's width, more than stuff_width_fraction 0.6"), std::string::npos) << m;
  // A larger stuff_area_fraction keeps it in the planning graph: accepted.
  NavigationMapOptions loose;
  loose.layers = 0;
  loose.stuff_area_fraction = 0.2;
  chain->segments[5] = Seg(50, 936);
  Navigator n(NavigationMap::Create(chain, loose));
  EXPECT_NO_THROW(n.SetGoal({NodeId(5)}));
}

// Issue 26: nodes a newer session marked stale are left out of the planning
// graph with drop_stale (the default), kept without; a stale goal is
// refused naming the mark and the option.
TEST(Navigator, StaleNodesLeaveThePlanningGraphWithDropStale) {
  auto chain = std::make_shared<TopologicalMap>(*Chain(3, true));
  chain->stale_nodes = {StaleNode{NodeId(3), 0, 0}};  // node 3 joins frame 1 to frame 2
  NavigationMapOptions o;
  o.layers = 0;
  ASSERT_TRUE(o.drop_stale);
  const auto dropped = NavigationMap::Create(chain, o);
  EXPECT_TRUE(dropped->dropped_stale()[3]);
  EXPECT_FALSE(dropped->stuff()[3]);  // not stuff: the controllers still see it
  for (const Edge& e : dropped->planning_graph().edges) EXPECT_TRUE(e.source != NodeId(3) && e.target != NodeId(3));
  Navigator n(dropped);
  n.SetGoal({NodeId(5)});
  EXPECT_FALSE(n.goal_distances()->Reachable(NodeId(0)));  // the way on went through node 3
  const std::string m = ErrorOf([&] { n.SetGoal({NodeId(3)}); });
  for (const char* part : {"goal node 3 (frame 1, segment 1)", "is stale", "drop_stale", "--drop-stale false"})
    EXPECT_NE(m.find(part), std::string::npos) << part << " in: " << m;
  o.drop_stale = false;
  const auto kept = NavigationMap::Create(chain, o);
  EXPECT_FALSE(kept->dropped_stale()[3]);
  EXPECT_EQ(kept->planning_graph().edges.size(), NavMap(Chain(3, true))->planning_graph().edges.size());
  Navigator k(kept);
  k.SetGoal({NodeId(5)});
  EXPECT_TRUE(k.goal_distances()->Reachable(NodeId(0)));
  // A map without marks plans the same either way.
  o.drop_stale = true;
  EXPECT_EQ(NavigationMap::Create(Chain(3, true), o)->planning_graph().edges.size(),
            kept->planning_graph().edges.size());
}

// Issue 26: two sessions of one 8-frame chain (frame f of session 0 is
// frame 8 + f of session 1). The planning graph keeps the cross-session
// edges whose pair rests on cross_session_min_inliers matches and, with
// cross_session_support, whose frame pair has a linked neighbour pair: a
// run of true links stays, a false link standing alone goes.
TEST(NavigationMap, CrossSessionEdgesKeptByInliersAndSupport) {
  auto two = std::make_shared<TopologicalMap>(*Chain(8, true));
  const TopologicalMap b = *Chain(8, true);
  const auto frames = static_cast<std::uint32_t>(two->NumFrames()), nodes = static_cast<std::uint32_t>(two->NumNodes());
  for (Frame f : b.frames) {
    f.id = FrameId(f.id.value + frames);
    f.session = 1;
    two->frames.push_back(f);
  }
  for (Node n : b.nodes) {
    n.id = NodeId(n.id.value + nodes);
    n.frame = FrameId(n.frame.value + frames);
    two->nodes.push_back(n);
  }
  two->segments.insert(two->segments.end(), b.segments.begin(), b.segments.end());
  for (Edge e : b.edges) two->edges.push_back(MakeEdge(NodeId(e.source.value + nodes), NodeId(e.target.value + nodes), e.type, e.similarity));
  Matrix d(two->descriptors.rows() + b.descriptors.rows(), two->descriptors.cols());
  d << two->descriptors, b.descriptors;
  two->descriptors = d;
  two->sessions = {Session{.id = NewSessionId()}, Session{.id = NewSessionId()}};
  auto cross = [&](std::uint32_t fa, std::uint32_t fb, std::uint32_t inliers) {
    two->edges.push_back(MakeEdge(NodeId(2 * fa), NodeId(2 * fb), EdgeType::kCrossSession, 0.95f, inliers));
  };
  cross(0, 8, 8), cross(1, 9, 8), cross(2, 10, 8);  // a run of true links
  cross(6, 8, 8);                                    // false, alone: frame 6 is not frame 0
  cross(3, 11, 4);                                   // true, beside (2, 10), on few matches
  ASSERT_NO_THROW(two->Validate());
  auto kept = [&](int min_inliers, int support) {
    NavigationMapOptions o;
    o.layers = 0;
    o.cross_session_min_inliers = min_inliers;
    o.cross_session_support = support;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (const Edge& e : NavigationMap::Create(two, o)->planning_graph().edges)
      if (e.type == EdgeType::kCrossSession)
        out.push_back({two->nodes[e.source.value].frame.value, two->nodes[e.target.value].frame.value});
    std::sort(out.begin(), out.end());
    return out;
  };
  using P = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
  EXPECT_EQ(kept(0, 0), (P{{0, 8}, {1, 9}, {2, 10}, {3, 11}, {6, 8}}));
  EXPECT_EQ(kept(6, 0), (P{{0, 8}, {1, 9}, {2, 10}, {6, 8}}));
  EXPECT_EQ(kept(0, 1), (P{{0, 8}, {1, 9}, {2, 10}, {3, 11}}));
  EXPECT_EQ(kept(6, 1), (P{{0, 8}, {1, 9}, {2, 10}}));
  // The false link shortcut frame 6 to the goal's frame; without it the path is the chain's.
  NavigationMapOptions o;
  o.layers = 0;
  EXPECT_EQ(o.cross_session_support, 1);  // the default
  o.cross_session_support = 0;
  Navigator all(NavigationMap::Create(two, o));
  all.SetGoal({NodeId(16)});  // session 1's frame 8: session 0's frame 0
  o.cross_session_support = 1;
  Navigator supported(NavigationMap::Create(two, o));
  supported.SetGoal({NodeId(16)});
  EXPECT_LT(all.goal_distances()->At(NodeId(13)), supported.goal_distances()->At(NodeId(13)));
  // The declared ranges, naming the field.
  o.cross_session_support = -1;
  EXPECT_NE(ErrorOf([&] { NavigationMap::Create(two, o); }).find("cross_session_support"), std::string::npos);
}

// Issue 24.13: descriptors of another dimension than the map's nodes' and
// segments in a frame of another aspect are refused before any product,
// naming both dimensions / sizes; in both modes, with or without a goal.
TEST(Navigator, ObservationOfAnotherDimensionOrAspectRefused) {
  for (const ControllerMode mode : {ControllerMode::kContinuous, ControllerMode::kDiscrete}) {
    NavigatorOptions o;
    o.mode = mode;
    Navigator n(NavMap(Chain(3, true)), o);
    for (const bool goal : {false, true}) {
      if (goal) n.SetGoal({NodeId(5)});
      for (const int dim : {1, 16, 5000}) {
        Observation obs = Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}});
        obs.descriptors = Matrix::Ones(2, dim) / std::sqrt(static_cast<float>(dim));
        const std::string m = ErrorOf([&] { n.Step(obs); });
        EXPECT_NE(m.find("descriptors have dimension " + std::to_string(dim) + " but the map's nodes have 8"),
                  std::string::npos)
            << m;
      }
      Observation wide = Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}});
      wide.image_size = cv::Size(200, 80);
      const std::string m = ErrorOf([&] { n.Step(wide); });
      EXPECT_NE(m.find("200 x 80"), std::string::npos) << m;
      EXPECT_NE(m.find("100 x 80"), std::string::npos) << m;
      Observation rows = Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}});
      rows.descriptors = OneHot({4});
      EXPECT_NE(ErrorOf([&] { n.Step(rows); }).find("2 segments but 1 descriptor rows"), std::string::npos);
    }
    // Twice the size, same aspect: accepted.
    Observation twice = Obs({{Seg(160, 1600), 4}, {Seg(40, 1600), 3}});
    twice.image_size = cv::Size(200, 160);
    EXPECT_NO_THROW(n.Step(twice));
  }
}

// Issue 24.1: a map built from the caller's own descriptors ('npy') cannot
// describe an image: Step(image) refuses, saying to pass masks and
// descriptors; descriptors of another dimension get the same advice.
TEST(Navigator, OwnDescriptorsMapSaysWhatToDo) {
  auto own = std::make_shared<TopologicalMap>(*Chain(3, true));
  own->descriptor_name = "npy";
  Navigator n(NavMap(own));
  n.SetGoal({NodeId(5)});
  std::string m = ErrorOf([&] { n.Step(cv::Mat(kImage, CV_8UC3, cv::Scalar(90, 120, 150))); });
  EXPECT_NE(m.find("this map was built with your own 8-dim descriptors"), std::string::npos) << m;
  EXPECT_NE(m.find("step(masks, descriptors)"), std::string::npos) << m;
  Observation obs = Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}});
  obs.descriptors = Matrix::Ones(2, 424) / std::sqrt(424.f);
  m = ErrorOf([&] { n.Step(obs); });
  EXPECT_NE(m.find("dimension 424 but the map's nodes have 8; this map was built with your own 8-dim"),
            std::string::npos)
      << m;
  // The Localizer refuses the same case with the same advice (one message).
  FrameObservation query;
  query.frame.width = kImage.width;
  query.frame.height = kImage.height;
  query.segments = obs.segments;
  query.descriptors = obs.descriptors;
  LocalizerOptions lo;
  lo.layers = 0;
  m = ErrorOf([&] { Localizer(*own, lo).Localize({query}); });
  EXPECT_NE(m.find("the localizer: the frame's descriptors have dimension 424 but the map's nodes have 8; this map "
                   "was built with your own 8-dim descriptors"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("localize(image, masks, descriptors)"), std::string::npos) << m;
  // The caller's descriptors of the map's dimension drive as ever.
  EXPECT_EQ(n.Step(Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}})).command.state, ControlState::kMove);
}

TEST(Navigator, DiscreteSearchesUnlocalizedThenFails) {
  NavigatorOptions o;
  o.mode = ControllerMode::kDiscrete;
  o.max_unlocalized_steps = 5;
  Navigator n(NavMap(Chain(3, true)), o);
  n.SetGoal({NodeId(5)});
  // Class 7 is nowhere in the map (nodes have classes 0..5).
  for (int i = 0; i < 5; ++i) {
    const NavigationStep s = n.Step(Obs({{Seg(50, 400), 7}}));
    EXPECT_EQ(s.command.state, ControlState::kLost) << i;
    EXPECT_EQ(s.command.v, 0);
    EXPECT_EQ(s.command.omega, o.discrete.search_omega);
    EXPECT_FALSE(s.Final());
    EXPECT_EQ(s.step, static_cast<std::size_t>(i + 1));
  }
  const NavigationStep s = n.Step(Obs({{Seg(50, 400), 7}}));
  EXPECT_EQ(s.command.state, ControlState::kFailed);
  EXPECT_EQ(s.reason, StopReason::kLostTooLong);
  ExpectZero(s);
  EXPECT_TRUE(n.plan().empty());
}

TEST(Navigator, DiscretePlansFromTheLocalizedFrameAndTracks) {
  NavigatorOptions o;
  o.mode = ControllerMode::kDiscrete;
  o.discrete.lookahead = 0;
  Navigator n(NavMap(Chain(3, true)), o);
  n.SetGoal({NodeId(5)});
  // Node 0 (class 0) and node 1 (class 1) seen: localized in frame 0, plan
  // 0/1 -> 2 -> ... -> 5; tracking the first plan node, right of centre.
  const NavigationStep s = n.Step(Obs({{Seg(70, 100), 1}, {Seg(30, 100), 0}}));
  ASSERT_FALSE(n.plan().empty());
  EXPECT_EQ(n.plan().back(), NodeId(5));
  EXPECT_EQ(s.command.state, ControlState::kTrack);
  ASSERT_TRUE(s.command.target);
  EXPECT_GE(s.path_length, 0);
  EXPECT_EQ(s.path_length, n.goal_distances()->At(*s.command.target));
  EXPECT_GT(s.command.v, 0);
  // The step carries its target's frame (what the reports localize a
  // discrete step in, without the map).
  EXPECT_EQ(s.target_frame, n.map().map().nodes[s.command.target->value].frame);
}

// Lost for replan_lost_steps frames: a plan from where the view localizes
// now; the lost frames count on across plans, so the search still ends
// after max_lost_steps.
TEST(Navigator, DiscreteReplansWhenLostAndTheSearchStaysBounded) {
  NavigatorOptions o;
  o.mode = ControllerMode::kDiscrete;
  o.discrete.lookahead = 0;
  o.discrete.done_frame_hops = -1;
  o.discrete.max_lost_steps = 7;
  o.replan_lost_steps = 3;
  Navigator n(NavMap(Chain(3, true)), o);
  n.SetGoal({NodeId(5)});
  ASSERT_EQ(n.Step(Obs({{Seg(30, 100), 0}, {Seg(70, 100), 1}})).command.state, ControlState::kTrack);
  EXPECT_EQ(n.plan().front(), NodeId(1));
  // Node 3 (frame 1) in view, the plan's node 1 not.
  const Observation elsewhere = Obs({{Seg(50, 100), 3}});
  for (int i = 0; i < 3; ++i) EXPECT_EQ(n.Step(elsewhere).command.state, ControlState::kLost) << i;
  EXPECT_EQ(n.replans(), 0);
  // The fourth lost frame plans again from frame 1: node 3 tracked.
  NavigationStep s = n.Step(elsewhere);
  EXPECT_EQ(n.replans(), 1);
  EXPECT_EQ(n.plan().front(), NodeId(3));
  EXPECT_EQ(s.command.state, ControlState::kTrack);
  // Node 2 alone in view: the view localizes in frame 1, but every plan
  // from there starts at node 3 (one hop less), never seen: lost through
  // two more replans, then failed after max_lost_steps (7) frames in a row,
  // and zero from then on.
  const Observation node2 = Obs({{Seg(50, 100), 2}});
  for (int i = 0; i < 7; ++i) EXPECT_EQ(n.Step(node2).command.state, ControlState::kLost) << i;
  EXPECT_EQ(n.replans(), 3);
  s = n.Step(node2);
  EXPECT_EQ(s.command.state, ControlState::kFailed);
  EXPECT_EQ(s.reason, StopReason::kLostTooLong);
  ExpectZero(s);
  EXPECT_EQ(n.Step(Obs({{Seg(50, 100), 3}})).reason, StopReason::kLostTooLong);
  // Without replanning the controller searches for node 1 regardless.
  o.replan_lost_steps = 0;
  Navigator stubborn(NavMap(Chain(3, true)), o);
  stubborn.SetGoal({NodeId(5)});
  stubborn.Step(Obs({{Seg(30, 100), 0}, {Seg(70, 100), 1}}));
  for (int i = 0; i < 5; ++i) EXPECT_EQ(stubborn.Step(elsewhere).command.state, ControlState::kLost);
  EXPECT_EQ(stubborn.replans(), 0);
  EXPECT_EQ(stubborn.plan().front(), NodeId(1));
  o.replan_lost_steps = -1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("replan_lost_steps"), std::string::npos) << error;
}

TEST(Navigator, ContinuousMovesThenReachesTheGoal) {
  Navigator n(NavMap(Chain(3, true)));
  n.SetGoal({NodeId(5)});
  // Nodes 3 (1 hop from the goal's track) and 4 seen: move, steering.
  NavigationStep s = n.Step(Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}}));
  EXPECT_EQ(s.command.state, ControlState::kMove);
  EXPECT_GT(s.command.v, 0);
  EXPECT_GE(s.path_length, 0);
  ASSERT_TRUE(s.command.localized_frame);
  // The goal (class 5) large and centred: done, and zero from now on.
  s = n.Step(Obs({{Seg(50, 2000), 5}, {Seg(80, 400), 4}}));
  EXPECT_EQ(s.command.state, ControlState::kDone);
  EXPECT_EQ(s.reason, StopReason::kGoalReached);
  ExpectZero(s);
  s = n.Step(Obs({{Seg(80, 400), 4}}));
  EXPECT_EQ(s.command.state, ControlState::kDone);
  ExpectZero(s);
}

TEST(Navigator, StopGivesZeroUntilTheNextGoal) {
  Navigator n(NavMap(Chain(3, true)));
  n.SetGoal({NodeId(5)});
  EXPECT_FALSE(n.Step(Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}})).Final());
  n.Stop();
  const NavigationStep s = n.Step(Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}}));
  EXPECT_EQ(s.command.state, ControlState::kStopped);
  EXPECT_EQ(s.reason, StopReason::kStopped);
  ExpectZero(s);
  n.SetGoal({NodeId(5)});
  EXPECT_EQ(n.Step(Obs({{Seg(80, 400), 4}, {Seg(20, 400), 3}})).command.state, ControlState::kMove);
}

TEST(Navigator, GoalHelpersNameWhatIsOutOfRange) {
  const auto map = Chain(3, true);
  EXPECT_EQ(NodeOfFrameSegment(*map, 1, 1), NodeId(3));
  try {
    NodeOfFrameSegment(*map, 1, 2);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("segment 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(NodeOfFrameSegment(*map, 3, 0), Error);
}

// Images in, commands out: a classical map of the demo sequence, and the
// Navigator fed the sequence's own frames localizes on them.
TEST(Navigator, ImagesInCommandsOut) {
  simulation::DemoSequenceOptions demo;
  demo.frames = 6;
  const std::vector<cv::Mat> images = simulation::RenderDemoSequence(demo);
  MapBuildOptions build;
  build.processing_width = images.front().cols;
  auto map = std::make_shared<const TopologicalMap>(BuildMapFromImages(images, build));
  Navigator n(NavigationMap::Create(map, NavigationMapOptions{}, build));
  const auto [first, last] = map->FrameNodes(FrameId(5));
  std::optional<NodeId> goal;  // a node of frame 5 that is not stuff
  for (std::uint32_t i = first.value; i < last.value && !goal; ++i)
    if (!n.map().stuff()[i]) goal = NodeId(i);
  ASSERT_TRUE(goal);
  n.SetGoal({*goal});
  const NavigationStep s = n.Step(images[1]);
  EXPECT_FALSE(s.Final()) << ControlStateName(s.command.state) << " " << StopReasonName(s.reason);
  EXPECT_FALSE(n.last_observation().segments.empty());
  EXPECT_EQ(n.last_image().size(), n.map().frame_size());
  ASSERT_TRUE(s.command.localized_frame);
  EXPECT_LE(s.command.localized_frame->value, 2u);  // near the frame it was shown
  EXPECT_THROW(n.Step(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))), Error);
  // Twice the size, same aspect: resized. Another aspect: refused, both sizes named.
  cv::Mat twice;
  cv::resize(images[1], twice, {}, 2, 2);
  EXPECT_NO_THROW(n.Step(twice));
  const cv::Mat wide = cv::repeat(images[1], 1, 2);
  try {
    n.Step(wide);
    ADD_FAILURE() << "an image of another aspect ratio was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(std::to_string(wide.cols) + " x " + std::to_string(wide.rows)), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(images[1].cols) + " x " + std::to_string(images[1].rows)), std::string::npos) << m;
  }
}

// A merged map (issue 26): the demo's frames 0-4 and 3-7 mapped apart and
// merged (sessions 0 and 1, linked by cross-session edges). The Navigator
// on it, with a goal only session 1 saw, localizes the first image (only
// session 0 saw it) with a path to the goal (from session 0's nodes it
// exists only over cross-session edges), localizes in session 1 (discrete:
// the tracked plan node's frame), and the sequence ends at the goal with
// no stop before; in both modes.
TEST(Navigator, DrivesAMergedMapAcrossSessions) {
  sessions::MergedDemo demo = sessions::MakeMergedDemo();
  const std::vector<cv::Mat>& images = demo.images;
  const MapBuildOptions& build = demo.build;
  auto map = std::make_shared<const TopologicalMap>(std::move(demo.map));
  ASSERT_EQ(map->NumSessions(), 2u);
  ASSERT_GT(map->CountEdges(EdgeType::kCrossSession), 0u) << "the sessions are not linked (test premise)";
  const FrameId last(static_cast<std::uint32_t>(map->NumFrames() - 1));
  ASSERT_EQ(map->frames[last.value].session, 1u);
  for (const ControllerMode mode : {ControllerMode::kContinuous, ControllerMode::kDiscrete}) {
    SCOPED_TRACE(ControllerModeName(mode));
    NavigatorOptions o;
    o.mode = mode;
    Navigator n(NavigationMap::Create(map, NavigationMapOptions{}, build), o);
    const auto [first, end] = map->FrameNodes(last);
    std::optional<NodeId> goal;  // a node of session 1's last frame that is not stuff
    for (std::uint32_t i = first.value; i < end.value && !goal; ++i)
      if (!n.map().stuff()[i]) goal = NodeId(i);
    ASSERT_TRUE(goal);
    n.SetGoal({*goal});
    // Session 0's nodes reach the goal only over the cross-session edges.
    bool reachable = false;
    for (std::uint32_t i = 0; i < map->SessionNodes(0).second.value; ++i)
      reachable = reachable || n.goal_distances()->Reachable(NodeId(i));
    ASSERT_TRUE(reachable) << "no node of session 0 reaches the goal";
    std::vector<std::uint32_t> sessions_seen;
    int last_path = -1;
    for (std::size_t k = 0; k < images.size(); ++k) {
      const NavigationStep s = n.Step(images[k]);
      const std::optional<FrameId> frame = mode == ControllerMode::kContinuous ? s.command.localized_frame
                                                                               : s.target_frame;
      if (k == 0) {
        ASSERT_TRUE(frame) << "image 0 not localized";
        EXPECT_GE(s.path_length, 0) << "image 0: no path to the goal in session 1";
      }
      if (frame) sessions_seen.push_back(map->frames[frame->value].session);
      last_path = s.path_length;
      if (s.Final()) {
        EXPECT_EQ(s.reason, StopReason::kGoalReached) << "image " << k << ": " << StopReasonName(s.reason);
        break;
      }
    }
    EXPECT_EQ(last_path, 0) << "the last image (the goal's frame) is not at the goal";
    EXPECT_NE(std::find(sessions_seen.begin(), sessions_seen.end(), 1u), sessions_seen.end())
        << "never localized in session 1";
  }
}

}  // namespace
}  // namespace robohop::navigation
