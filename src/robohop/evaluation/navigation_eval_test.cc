// Closed-loop navigation in the simulator: short episodes that must succeed,
// the metrics' definitions, and the seed list parser.
#include <algorithm>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/evaluation/navigation_eval_world.h"

namespace robohop {
namespace {

NavigationEvalOptions SmallSuite(const std::string& setting, const std::string& mode) {
  NavigationEvalOptions o;
  o.seeds = {3};
  o.episodes = 1;
  o.world.rooms = 2;
  o.world.min_objects = 12;
  o.world.max_objects = 16;
  o.settings = {fields::ParseEnum<NavigationSetting>(setting, "setting")};
  o.modes = {fields::ParseEnum<navigation::ControllerMode>(mode, "mode")};
  o.splits = {NavigationSplit::kEasy};
  o.max_steps = 150;
  o.threads = 1;
  return o;
}

void ExpectConsistent(const NavigationEpisode& e, const NavigationEvalOptions& o) {
  EXPECT_GT(e.start_distance, o.success_distance);
  EXPECT_EQ(e.success, e.final_distance <= o.success_distance);
  EXPECT_LE(e.steps, o.max_steps);
  EXPECT_EQ(e.trajectory.size(), static_cast<std::size_t>(e.steps) + 1);
  EXPECT_GE(e.spl, 0);
  EXPECT_LE(e.spl, 1);
  EXPECT_LE(e.soft_spl, 1);
  if (!e.success) {
    EXPECT_EQ(e.spl, 0);
  }
}

// SPL and soft SPL of constructed episodes, worked out by hand from the
// definitions (navigation_eval.h), success distance 1 m, start 5 m from the
// goal, so the shortest path to the success region is 5 - 1 = 4 m:
//  - reached (final 0.6 m) over 6 m of path: efficiency 4 / max(4, 6) = 2/3,
//    SPL = 1 * 2/3; progress 1 - 0.6 / 5 = 0.88, soft SPL 0.88 * 2/3 = 0.58666...
//  - stopped short (final 2 m) after 3 m: not a success, SPL 0; efficiency
//    4 / max(4, 3) = 1 (a path shorter than the shortest is not rewarded
//    above 1), progress 1 - 2 / 5 = 0.6, soft SPL 0.6.
//  - walked away (final 7 m) over 10 m: SPL 0, progress 1 - 7/5 < 0 clipped
//    to 0, soft SPL 0.
//  - reached exactly at the edge (final 1 m) along the shortest 4 m: SPL 1,
//    progress 1 - 1/5 = 0.8, soft SPL 0.8.
TEST(NavigationEval, SplAndSoftSplOfHandComputedEpisodes) {
  struct Case {
    double final_distance, path_length;
    bool success;
    double spl, soft_spl;
  };
  for (const Case& c : {Case{0.6, 6.0, true, 2.0 / 3.0, 0.88 * 2.0 / 3.0}, Case{2.0, 3.0, false, 0.0, 0.6},
                        Case{7.0, 10.0, false, 0.0, 0.0}, Case{1.0, 4.0, true, 1.0, 0.8}}) {
    NavigationEpisode e;
    e.start_distance = 5.0;
    e.final_distance = c.final_distance;
    e.path_length = c.path_length;
    internal::ScoreEpisode(1.0, &e);
    SCOPED_TRACE(::testing::Message() << "final " << c.final_distance << " path " << c.path_length);
    EXPECT_EQ(e.success, c.success);
    EXPECT_DOUBLE_EQ(e.shortest, 4.0);
    EXPECT_NEAR(e.spl, c.spl, 1e-12);
    EXPECT_NEAR(e.soft_spl, c.soft_spl, 1e-12);
  }
}

TEST(NavigationEval, GroundTruthContinuousEpisodeSucceeds) {
  const NavigationEvalOptions o = SmallSuite("ground-truth", "continuous");
  const NavigationEvalResult r = EvaluateNavigation(o);
  ASSERT_EQ(r.episodes.size(), 1u);
  const NavigationEpisode& e = r.episodes[0];
  ExpectConsistent(e, o);
  EXPECT_TRUE(e.success) << "final distance " << e.final_distance << " state " << e.final_state << " steps "
                         << e.steps << " goal nodes " << e.goal_nodes;
  EXPECT_GT(e.spl, 0);
  EXPECT_DOUBLE_EQ(r.success_rate, 1.0);
}

TEST(NavigationEval, ClassicalContinuousEpisodeSucceeds) {
  NavigationEvalOptions o = SmallSuite("classical", "continuous");
  o.camera.width = 160;  // keeps the test fast (the suite runs 320 x 240)
  o.camera.height = 120;
  const NavigationEvalResult r = EvaluateNavigation(o);
  ASSERT_EQ(r.episodes.size(), 1u);
  ExpectConsistent(r.episodes[0], o);
  EXPECT_TRUE(r.episodes[0].success) << "final distance " << r.episodes[0].final_distance << " state "
                                     << r.episodes[0].final_state;
}

// Issue 26: with a change, each episode runs in the changed world with the
// first session's map (taught before the change), the second's (after it)
// and their merge; the merge holds both sessions, linked, and its goal set
// nodes of both; the first session's goal nodes are its own.
TEST(NavigationEval, ChangeRunsEachEpisodeWithTheFirstSecondAndMergedMaps) {
  NavigationEvalOptions o = SmallSuite("classical", "continuous");
  o.camera.width = 160;
  o.camera.height = 120;
  o.change = 0.3;
  const NavigationEvalResult r = EvaluateNavigation(o);
  ASSERT_EQ(r.episodes.size(), 3u);
  ASSERT_EQ(r.summaries.size(), 3u);
  EXPECT_EQ(r.summaries[0].map, NavigationMapKind::kFirst);
  EXPECT_EQ(r.summaries[1].map, NavigationMapKind::kSecond);
  EXPECT_EQ(r.summaries[2].map, NavigationMapKind::kMerged);
  ASSERT_EQ(r.merges.size(), 1u);
  const NavigationSeedMerge& m = r.merges[0];
  EXPECT_GT(m.cross_session_edges, 0u);
  EXPECT_FALSE(m.changes.empty());
  // The checks against the instance images: most links join one object
  // seen twice; the planning graph keeps a part of them; the marks and the
  // changed objects' nodes are counted among the first session's.
  EXPECT_GT(2 * m.cross_session_edges_same_object, m.cross_session_edges);
  EXPECT_LE(m.cross_session_edges_far, m.cross_session_edges);
  EXPECT_GT(m.planning_cross_session_edges, 0u);
  EXPECT_LE(m.planning_cross_session_edges, m.cross_session_edges);
  EXPECT_LE(m.planning_cross_session_edges_far, m.planning_cross_session_edges);
  EXPECT_LE(m.stale_nodes_changed, m.stale_nodes);
  EXPECT_GT(m.changed_nodes, 0u);
  EXPECT_LT(m.changed_nodes, m.first_nodes);
  for (const NavigationEpisode& e : r.episodes) {
    EXPECT_EQ(e.goal_instance, r.episodes[0].goal_instance);  // one goal, three maps
    if (e.map == NavigationMapKind::kSecond) {
      ExpectConsistent(e, o);
      for (const std::uint32_t n : e.goal_node_ids) EXPECT_LT(n, m.second_nodes);
    }
    if (e.map == NavigationMapKind::kFirst)
      for (const std::uint32_t n : e.goal_node_ids) EXPECT_LT(n, m.first_nodes);
    if (e.map == NavigationMapKind::kMerged) {
      ASSERT_FALSE(e.goal_node_ids.empty());
      EXPECT_GE(e.goal_node_ids.back(), m.first_nodes);  // the second session's views of the goal
      EXPECT_LT(e.goal_node_ids.back(), m.first_nodes + m.second_nodes);
    }
  }
  // The episodes run in the changed world: the world of the seed with the change.
  auto w = internal::PrepareSeed(3, o, true, false);
  EXPECT_TRUE(w->first_world.changes().empty());
  EXPECT_EQ(w->world.changes().size(), m.changes.size());
  EXPECT_EQ(w->classical_merged->map().NumSessions(), 2u);
  EXPECT_EQ(w->classical_merged->map().NumNodes(), m.first_nodes + m.second_nodes);
  // The classical setting alone: the other settings have no merged map.
  o.settings = {NavigationSetting::kGroundTruth};
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("got setting ground-truth"), std::string::npos) << error;
}

// change_maps runs a subset of the three maps (an ablation of the merge
// reruns the merged map alone): the episodes of the listed maps only, in
// the declared order whatever the list's; the merge is built (and checked,
// `merges`) only when listed; "teach" and an empty list are refused.
TEST(NavigationEval, ChangeMapsRunsTheListedMapsAlone) {
  NavigationEvalOptions o = SmallSuite("classical", "continuous");
  o.camera.width = 160;
  o.camera.height = 120;
  o.change = 0.3;
  o.max_steps = 20;
  o.change_maps = {NavigationMapKind::kSecond};
  NavigationEvalResult r = EvaluateNavigation(o);
  ASSERT_EQ(r.episodes.size(), 1u);
  EXPECT_EQ(r.episodes[0].map, NavigationMapKind::kSecond);
  EXPECT_TRUE(r.merges.empty());  // no merge built
  o.change_maps = {NavigationMapKind::kMerged, NavigationMapKind::kFirst};
  r = EvaluateNavigation(o);
  ASSERT_EQ(r.episodes.size(), 2u);
  EXPECT_EQ(r.episodes[0].map, NavigationMapKind::kFirst);
  EXPECT_EQ(r.episodes[1].map, NavigationMapKind::kMerged);
  ASSERT_EQ(r.merges.size(), 1u);
  EXPECT_GT(r.merges[0].cross_session_edges, 0u);
  std::string error;
  o.change_maps = {NavigationMapKind::kTeach};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("got teach"), std::string::npos) << error;
  o.change_maps.clear();
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("change_maps must not be empty"), std::string::npos) << error;
  o.change = 0;  // without a change the list is not used
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

// The merged map's goal set: every view of the goal in the second session
// (the world as it is), and of the first session's views those a
// cross-session edge joins to one of them (the object seen at the same
// place; a moved object's old views are left out). The first map's goal
// set is its own views, unfiltered.
TEST(NavigationEval, MergedGoalSetKeepsTheFirstSessionViewsLinkedToTheSecond) {
  NavigationEvalOptions o = SmallSuite("classical", "continuous");
  o.camera.width = 160;
  o.camera.height = 120;
  o.change = 0.3;
  auto w = internal::PrepareSeed(3, o, true, false);
  const TopologicalMap& merged = w->classical_merged->map();
  const std::uint32_t second_node = merged.SessionNodes(1).first.value;
  const std::uint32_t second_frame = static_cast<std::uint32_t>(w->first_ids.size());
  std::size_t linked_first = 0, goals = 0;
  for (const internal::GoalChoice& goal : w->goals) {
    const std::vector<NodeId> nodes =
        internal::EpisodeGoalNodes(*w, NavigationMapKind::kMerged, merged, goal, o);
    const std::vector<NodeId> second = internal::GoalNodesOf(w->teach_ids, merged, second_frame, goal);
    ASSERT_FALSE(second.empty());
    for (const NodeId n : second) EXPECT_NE(std::find(nodes.begin(), nodes.end(), n), nodes.end());
    for (const NodeId n : nodes) {
      if (n.value >= second_node) continue;
      ++linked_first;
      bool linked = false;
      for (const Edge& e : merged.edges)
        if (e.type == EdgeType::kCrossSession &&
            ((e.source == n && std::find(second.begin(), second.end(), e.target) != second.end()) ||
             (e.target == n && std::find(second.begin(), second.end(), e.source) != second.end())))
          linked = true;
      EXPECT_TRUE(linked) << "first-session goal node " << n.value << " not linked to a second-session view";
    }
    const std::vector<NodeId> first =
        internal::EpisodeGoalNodes(*w, NavigationMapKind::kFirst, w->classical_first->map(), goal, o);
    goals += first.size();
  }
  EXPECT_GT(goals, 0u);  // the first map keeps its own views
  EXPECT_GT(linked_first, 0u);  // a kept object's views in both sessions
}

TEST(NavigationEval, GroundTruthObservationIsOneHotPerInstance) {
  cv::Mat ids(20, 40, CV_32S, cv::Scalar(1));
  ids(cv::Rect(0, 0, 10, 10)).setTo(5);
  ids(cv::Rect(30, 10, 10, 10)).setTo(7);
  ids.at<int>(19, 39) = 9;  // one pixel: under the area threshold
  const navigation::Observation obs = internal::GroundTruthObservation(ids, 10, 0.01);
  ASSERT_EQ(obs.segments.size(), 3u);  // ids 1, 5, 7
  EXPECT_EQ(obs.segments[1].area, 100);
  EXPECT_NEAR(obs.segments[2].centroid_x, 34.5, 0.1);
  EXPECT_EQ(obs.descriptors(1, 5), 1.f);
  EXPECT_EQ(obs.descriptors.row(1).sum(), 1.f);
}

TEST(NavigationEval, SeedListsAndBadOptions) {
  EXPECT_EQ(ParseSeedList("1-3,7"), (std::vector<std::uint32_t>{1, 2, 3, 7}));
  EXPECT_EQ(ParseSeedList("5"), (std::vector<std::uint32_t>{5}));
  EXPECT_THROW(ParseSeedList("3-1"), Error);
  EXPECT_THROW(ParseSeedList("a"), Error);
  EXPECT_THROW(ParseSeedList(""), Error);
  NavigationEvalOptions o;
  o.splits = {};
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("splits"), std::string::npos);
  EXPECT_THROW(EvaluateNavigation(o), Error);
  o = NavigationEvalOptions{};
  o.settings = {static_cast<NavigationSetting>(7)};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "settings must be classical, ground-truth or random-walk, got 'unknown'");
  // The seeds' text as the CLI gives it (the declared field: spans A-B).
  fields::SetByName(o, "seeds", std::string("2-4,9"));
  EXPECT_EQ(o.seeds, (std::vector<std::uint32_t>{2, 3, 4, 9}));
  fields::SetByName(o, "modes", std::string("both"));
  EXPECT_EQ(o.modes.size(), 2u);
  fields::SetByName(o, "splits", std::string("hard,all"));
  EXPECT_EQ(o.splits, (std::vector<NavigationSplit>{NavigationSplit::kHard, NavigationSplit::kEasy,
                                                    NavigationSplit::kFull}));
}

// Settings, splits and modes are enums whose declared names are the ones
// the JSON, the CSV and the CLI have always used.
TEST(NavigationEval, SettingSplitAndModeNamesAreTheReportedOnes) {
  EXPECT_STREQ(fields::NameOf(NavigationSetting::kClassical), "classical");
  EXPECT_STREQ(fields::NameOf(NavigationSetting::kGroundTruth), "ground-truth");
  EXPECT_STREQ(fields::NameOf(NavigationSetting::kRandomWalk), "random-walk");
  EXPECT_STREQ(fields::NameOf(NavigationSplit::kEasy), "easy");
  EXPECT_STREQ(fields::NameOf(NavigationSplit::kHard), "hard");
  EXPECT_STREQ(fields::NameOf(NavigationSplit::kFull), "full");
  EXPECT_STREQ(EpisodeModeName(navigation::ControllerMode::kDiscrete), "discrete");
  EXPECT_STREQ(EpisodeModeName(std::nullopt), "random");
  EXPECT_EQ(fields::ParseEnum<NavigationSplit>("hard", "--split"), NavigationSplit::kHard);
  try {
    fields::ParseEnum<NavigationSplit>("medium", "--split");
    ADD_FAILURE() << "medium accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--split: easy, hard or full, got 'medium'");
  }
}

}  // namespace
}  // namespace robohop
