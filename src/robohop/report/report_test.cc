// The shared JSON writers report the typed results' fields.
#include "robohop/report/report.h"

#include <gtest/gtest.h>

namespace robohop::report {
namespace {

// Two frames of two nodes: 0-1 and 2-3 intra, 1-2 inter.
TopologicalMap TwoFrames() {
  TopologicalMap map;
  for (std::uint32_t f = 0; f < 2; ++f) {
    map.frames.push_back({FrameId(f), "", 10, 10});
    for (std::uint32_t k = 0; k < 2; ++k) {
      const auto n = static_cast<std::uint32_t>(map.nodes.size());
      map.nodes.push_back({NodeId(n), FrameId(f), k, 2.f + k, 3.f});
      map.segments.emplace_back();
    }
  }
  map.descriptors = Matrix::Identity(4, 4);
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra), MakeEdge(NodeId(1), NodeId(2), EdgeType::kInter, 0.9f),
               MakeEdge(NodeId(2), NodeId(3), EdgeType::kIntra)};
  return map;
}

TEST(Report, PlanJsonListsNodesEdgesTracksAndHops) {
  const TopologicalMap map = TwoFrames();
  const Planner planner(map, PlanMode::kIntraDt);
  const PlanResult plan = planner.Plan({NodeId(0)}, {NodeId(3)});
  const Json j = PlanJson(map, plan, PlanMode::kIntraDt);
  EXPECT_EQ(j["status"], "found");
  EXPECT_EQ(j["mode"], "intra-dt");
  EXPECT_EQ(j["cost"], 2);
  EXPECT_EQ(j["hops"], 2);
  ASSERT_EQ(j["nodes"].size(), 4u);
  EXPECT_EQ(j["nodes"][3]["node"], 3);
  EXPECT_EQ(j["nodes"][3]["frame"], 1);
  EXPECT_EQ(j["nodes"][3]["segment"], 1);
  ASSERT_EQ(j["edges"].size(), 3u);
  EXPECT_EQ(j["edges"][1]["type"], "inter");
  EXPECT_EQ(j["edges"][1]["weight"], 0);
  ASSERT_EQ(j["tracks"].size(), plan.tracks.size());
  const Json none = PlanJson(map, PlanResult{}, PlanMode::kIntraAll);
  EXPECT_EQ(none["status"], "unreachable");
  EXPECT_TRUE(none["nodes"].empty());
}

TEST(Report, LocalizationJsonHasNullFrameWhenNotLocalized) {
  QueryLocalization q;
  q.path = "q.png";
  q.segments = 7;
  Json j = LocalizationJson(q);
  EXPECT_TRUE(j["frame"].is_null());
  EXPECT_EQ(j["segments"], 7);
  q.frame = FrameId(4);
  q.votes = 2;
  q.matches.push_back({3, NodeId(9), FrameId(4), 0.98f});
  j = LocalizationJson(q);
  EXPECT_EQ(j["frame"], 4);
  EXPECT_EQ(j["votes"], 2);
  ASSERT_EQ(j["matches"].size(), 1u);
  EXPECT_EQ(j["matches"][0]["segment"], 3);
  EXPECT_EQ(j["matches"][0]["node"], 9);
}

TEST(Report, NavigationStepJsonSaysStateReasonAndCommand) {
  navigation::NavigationStep s;
  s.step = 12;
  s.command.state = navigation::ControlState::kTrack;
  s.command.v = 0.4;
  s.command.omega = -0.2;
  s.command.target = NodeId(17);
  s.command.plan_step = 3;
  s.command.matches.resize(2);
  s.path_length = 5;
  Json j = NavigationStepJson(s);
  EXPECT_EQ(j["step"], 12);
  EXPECT_EQ(j["state"], "track");
  EXPECT_EQ(j["reason"], "none");
  EXPECT_DOUBLE_EQ(j["omega"].get<double>(), -0.2);
  EXPECT_EQ(j["matches"], 2);
  EXPECT_EQ(j["path_length"], 5);
  EXPECT_EQ(j["target_node"], 17);
  EXPECT_FALSE(j.contains("localized_frame"));
  s.command = navigation::Command{};
  s.command.state = navigation::ControlState::kFailed;
  s.reason = navigation::StopReason::kUnreachable;
  s.command.localized_frame = FrameId(2);
  j = NavigationStepJson(s);
  EXPECT_EQ(j["state"], "failed");
  EXPECT_EQ(j["reason"], "goal unreachable");
  EXPECT_EQ(j["localized_frame"], 2);
  EXPECT_FALSE(j.contains("target_node"));
}

// The typed step is the one rule the JSON and the ROS status share: the
// localized frame is the continuous vote, else (discrete) the tracked plan
// node's frame: the step's target_frame, or the map's when it is given.
TEST(Report, NavigationStepReportHasOneLocalizedFrameRule) {
  const TopologicalMap map = TwoFrames();
  navigation::NavigationStep s;
  s.step = 4;
  s.command.state = navigation::ControlState::kTrack;
  s.command.target = NodeId(3);  // frame 1
  s.command.plan_step = 2;
  NavigationStepReport r = ReportNavigationStep(s, &map);
  EXPECT_EQ(r.localized_frame, std::optional<std::uint32_t>(1));
  EXPECT_EQ(r.target_node, std::optional<std::uint32_t>(3));
  EXPECT_EQ(r.plan_step, 2u);
  EXPECT_EQ(r.state, "track");
  EXPECT_FALSE(r.final);
  EXPECT_EQ(NavigationStepJson(r)["localized_frame"], 1);
  EXPECT_FALSE(ReportNavigationStep(s).localized_frame);  // no map, no target_frame: unknown
  s.target_frame = FrameId(1);  // what a Navigator's discrete step carries: no map needed
  EXPECT_EQ(ReportNavigationStep(s).localized_frame, std::optional<std::uint32_t>(1));
  EXPECT_EQ(NavigationStepJson(s)["localized_frame"], 1);
  s.command.localized_frame = FrameId(0);                  // the vote wins
  EXPECT_EQ(ReportNavigationStep(s, &map).localized_frame, std::optional<std::uint32_t>(0));
  s.command = navigation::Command{};
  s.command.state = navigation::ControlState::kDone;
  s.reason = navigation::StopReason::kGoalReached;
  r = ReportNavigationStep(s, &map);
  EXPECT_FALSE(r.localized_frame);
  EXPECT_FALSE(r.target_node);
  EXPECT_TRUE(r.final);
  EXPECT_EQ(r.reason, "goal reached");
  EXPECT_EQ(NavigationStepJson(r), NavigationStepJson(s));
}

TEST(Report, MapSummaryCountsTheMapAndWritesOneSetOfKeys) {
  TopologicalMap map = TwoFrames();
  map.descriptor_name = "test-v1";
  map.clip = Matrix::Zero(4, 3);
  map.build_options_json = R"({"width": 10})";
  const MapSummary s = Summarize(map, 2);
  EXPECT_EQ(s.frames, 2u);
  EXPECT_EQ(s.nodes, 4u);
  EXPECT_EQ(s.intra_edges, 2u);
  EXPECT_EQ(s.inter_edges, 1u);
  EXPECT_EQ(s.descriptor_dim, 4);
  EXPECT_EQ(s.clip_dim, 3);
  const Json j = MapSummaryJson(s);
  EXPECT_EQ(j["descriptor_name"], "test-v1");
  EXPECT_EQ(j["has_clip"], true);
  EXPECT_EQ(j["clip_dim"], 3);
  EXPECT_EQ(j["keypoints"], false);
  EXPECT_EQ(j["frame_size"], Json::array({10, 10}));
  EXPECT_EQ(j["schema_version"], 2);
  EXPECT_EQ(j["build_options"]["width"], 10);
  // Without a file the schema version is unknown and left out, not guessed.
  EXPECT_FALSE(MapSummaryJson(Summarize(map)).contains("schema_version"));
}

TEST(Report, MapSummaryOfRecordedOptionsThatAreNotJsonIsRefused) {
  TopologicalMap map = TwoFrames();
  map.build_options_json = "{not json";
  EXPECT_THROW(Summarize(map), Error);
}

// Issue 26: TwoFrames as two sessions, joined by the cross-session edge 1-2.
TopologicalMap TwoSessions() {
  TopologicalMap map = TwoFrames();
  map.frames[1].session = 1;
  map.edges[1].type = EdgeType::kCrossSession;
  map.edges[1].inliers = 17;
  map.sessions = {Session{.id = "0123456789abcdef0123456789abcdef", .name = "day", .created = "2026-12-22T06:30:00Z",
                          .source = "day/", .descriptor_name = "test-v1", .descriptor_dim = 4},
                  Session{.id = "fedcba9876543210fedcba9876543210", .name = "night", .descriptor_name = "test-v1",
                          .descriptor_dim = 4}};
  map.stale_nodes = {StaleNode{NodeId(0), 0, 1}};
  map.descriptor_name = "test-v1";
  map.Validate();
  return map;
}

TEST(Report, PlanJsonGivesEachNodesKeyAndTheSessionsItCrosses) {
  const TopologicalMap map = TwoSessions();
  const Planner planner(map, PlanMode::kIntraDt);
  const PlanResult plan = planner.Plan({NodeId(0)}, {NodeId(3)});
  const Json j = PlanJson(map, plan, PlanMode::kIntraDt);
  ASSERT_EQ(j["nodes"].size(), 4u);
  EXPECT_EQ(j["nodes"][0]["node"], 0);  // the existing keys stay
  EXPECT_EQ(j["nodes"][1]["key"], Json({{"session", "0123456789abcdef0123456789abcdef"}, {"index", 1}}));
  EXPECT_EQ(j["nodes"][1]["session"], 0);
  EXPECT_EQ(j["nodes"][3]["key"], Json({{"session", "fedcba9876543210fedcba9876543210"}, {"index", 1}}));
  EXPECT_EQ(j["nodes"][3]["session"], 1);
  EXPECT_EQ(j["edges"][1]["type"], "cross-session");
  EXPECT_EQ(j["edges"][1]["weight"], 0);
  ASSERT_EQ(j["sessions"].size(), 2u);
  EXPECT_EQ(j["sessions"][0], Json({{"index", 0}, {"id", "0123456789abcdef0123456789abcdef"}, {"name", "day"}}));
  EXPECT_EQ(j["sessions"][1]["name"], "night");
  // A map without session records: one session, id "".
  const Json one = PlanJson(TwoFrames(), Planner(TwoFrames(), PlanMode::kIntraDt).Plan({NodeId(0)}, {NodeId(3)}),
                            PlanMode::kIntraDt);
  EXPECT_EQ(one["nodes"][3]["key"], Json({{"session", ""}, {"index", 3}}));
  EXPECT_EQ(one["sessions"].size(), 1u);
}

TEST(Report, LocalizationJsonWithTheMapSaysTheSessionAndTheMatchedKeys) {
  const TopologicalMap map = TwoSessions();
  QueryLocalization q;
  q.path = "q.png";
  Json j = LocalizationJson(q, &map);
  EXPECT_TRUE(j["session"].is_null());
  EXPECT_TRUE(LocalizationJson(q)["session"].is_null());
  q.frame = FrameId(1);
  q.session = 1;  // as the Localizer sets them
  q.session_id = "fedcba9876543210fedcba9876543210";
  q.session_name = "night";
  q.matches.push_back({0, NodeId(3), FrameId(1), 0.99f});
  EXPECT_FALSE(LocalizationJson(q)["matches"][0].contains("key"));  // keys need the map
  j = LocalizationJson(q, &map);
  EXPECT_EQ(j["frame"], 1);
  EXPECT_EQ(j["session"], Json({{"index", 1}, {"id", "fedcba9876543210fedcba9876543210"}, {"name", "night"}}));
  EXPECT_EQ(j["matches"][0]["node"], 3);
  EXPECT_EQ(j["matches"][0]["key"], Json({{"session", "fedcba9876543210fedcba9876543210"}, {"index", 1}}));
}

TEST(Report, MapSummaryListsTheSessionsAndCrossSessionEdges) {
  const Json j = MapSummaryJson(Summarize(TwoSessions()));
  EXPECT_EQ(j["inter_edges"], 0);
  EXPECT_EQ(j["intra_edges"], 2);
  EXPECT_EQ(j["cross_session_edges"], 1);
  EXPECT_EQ(j["stale_nodes"], 1);
  ASSERT_EQ(j["sessions"].size(), 2u);
  EXPECT_EQ(j["sessions"][0], Json({{"id", "0123456789abcdef0123456789abcdef"},
                                    {"name", "day"},
                                    {"created", "2026-12-22T06:30:00Z"},
                                    {"source", "day/"},
                                    {"first_frame", 0},
                                    {"frames", 1},
                                    {"first_node", 0},
                                    {"nodes", 2},
                                    {"descriptor_name", "test-v1"},
                                    {"descriptor_dim", 4}}));
  EXPECT_EQ(j["sessions"][1]["first_node"], 2);
  EXPECT_EQ(j["sessions"][1]["nodes"], 2);
  // A map without records: one session of every frame, id "".
  const Json one = MapSummaryJson(Summarize(TwoFrames()));
  ASSERT_EQ(one["sessions"].size(), 1u);
  EXPECT_EQ(one["sessions"][0]["id"], "");
  EXPECT_EQ(one["sessions"][0]["frames"], 2);
  EXPECT_EQ(one["sessions"][0]["descriptor_dim"], 4);
  EXPECT_EQ(one["cross_session_edges"], 0);
}

}  // namespace
}  // namespace robohop::report
