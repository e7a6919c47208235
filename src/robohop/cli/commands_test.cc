// End-to-end runs through the typed command functions.
#include <filesystem>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/cli/commands.h"
#include "robohop/cli/navigation_commands.h"
#include "robohop/core/error.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/test_maps.h"
#include "robohop/testing/testing.h"

namespace robohop::cli {
namespace {

// plan's result is typed: its status (not a JSON string) gives the exit
// code, 0 found and 3 unreachable, and the JSON says the same.
TEST(Plan, TypedStatusGivesTheExitCode) {
  testing::TempDir tmp;
  TopologicalMap map = testing::MakeTestMap({});  // 4 frames, inter edges to the previous frame
  std::erase_if(map.edges, [&](const Edge& e) {   // cut frames 0-1 off from frames 2-3
    const std::uint32_t fa = map.nodes[e.source.value].frame.value, fb = map.nodes[e.target.value].frame.value;
    return e.type == EdgeType::kInter && std::min(fa, fb) < 2 && std::max(fa, fb) >= 2;
  });
  const std::string path = tmp.File("cut.robohop");
  SaveNewMap(map, path);
  PlanCommand p;
  p.map = path;
  p.endpoints.from_frame = 0;
  p.endpoints.to_frame = 1;
  const PlanReport found = RunPlan(p);
  EXPECT_EQ(found.plan.status, PlanResult::Status::kFound);
  EXPECT_EQ(ResultJson(found)["status"], "found");
  p.endpoints.to_frame = 3;
  const PlanReport cut = RunPlan(p);
  EXPECT_EQ(cut.plan.status, PlanResult::Status::kUnreachable);
  EXPECT_EQ(ResultJson(cut)["status"], "unreachable");
  EXPECT_EQ(FormatPlan(cut), "no path: the goal is unreachable from the start\n");
  EXPECT_EQ(RunRobohop("plan " + path + " --from-frame 0 --to-frame 1", tmp).code, 0);
  const CliRun r = RunRobohop("plan " + path + " --from-frame 0 --to-frame 3 --json", tmp);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(r.Json()["status"], "unreachable");
}

// A plan across sessions of a merged map (issue 26): --json types the step
// between them cross-session, and the text names the sessions it passes.
TEST(Plan, AcrossSessionsTheTextNamesThemAndTheirSteps) {
  TopologicalMap map = testing::RandomMap({2, 2, 2}, 0, 7);
  map.frames[2].session = 1;
  map.sessions = {Session{.id = "0123456789abcdef0123456789abcdef", .name = "day"},
                  Session{.id = "fedcba9876543210fedcba9876543210", .name = ""}};
  map.edges = {MakeEdge(NodeId(0), NodeId(1), EdgeType::kIntra), MakeEdge(NodeId(1), NodeId(2), EdgeType::kInter),
               MakeEdge(NodeId(2), NodeId(3), EdgeType::kIntra), MakeEdge(NodeId(3), NodeId(4), EdgeType::kCrossSession),
               MakeEdge(NodeId(4), NodeId(5), EdgeType::kIntra)};
  PlanReport r;
  r.map = "merged.db";
  r.graph = std::make_shared<const TopologicalMap>(map);
  r.plan = Planner(*r.graph, PlanMode::kIntraDt).Plan({NodeId(0)}, {NodeId(5)});
  const Json j = ResultJson(r);
  ASSERT_EQ(j["edges"].size(), 5u);
  EXPECT_EQ(j["edges"][1]["type"], "inter");
  EXPECT_EQ(j["edges"][3]["type"], "cross-session");
  const std::string text = FormatPlan(r);
  EXPECT_NE(text.find("  sessions: day -> session 1 (1 cross-session steps)\n"), std::string::npos) << text;
  // One session: no such line.
  r.plan = Planner(*r.graph, PlanMode::kIntraDt).Plan({NodeId(0)}, {NodeId(3)});
  EXPECT_EQ(FormatPlan(r).find("sessions:"), std::string::npos) << FormatPlan(r);
}

// eval navigation's typed report: the JSON names settings, modes and
// splits as always ("random" for the random walk's mode), --no-episodes
// leaves the array out of the JSON only, and the text counts the episodes
// run (it said 0 with --no-episodes when it read the JSON back).
TEST(EvalNavigationReport, JsonNamesAndTextCountFromTheTypedResult) {
  EvalNavigationReport r;
  r.list_episodes = false;
  r.result.episodes.resize(3);
  r.result.episodes[0].setting = NavigationSetting::kRandomWalk;
  r.result.episodes[1].mode = navigation::ControllerMode::kDiscrete;
  r.result.episodes[1].split = NavigationSplit::kFull;
  NavigationSummary g;
  g.setting = NavigationSetting::kGroundTruth;
  g.mode = navigation::ControllerMode::kContinuous;
  g.split = NavigationSplit::kHard;
  g.episodes = 3;
  r.result.summaries = {g, NavigationSummary{}};
  r.result.summaries[1].setting = NavigationSetting::kRandomWalk;
  Json j = ResultJson(r);
  EXPECT_EQ(j["episodes"], Json::array());
  EXPECT_EQ(j["summaries"][0]["setting"], "ground-truth");
  EXPECT_EQ(j["summaries"][0]["mode"], "continuous");
  EXPECT_EQ(j["summaries"][0]["split"], "hard");
  EXPECT_EQ(j["summaries"][1]["mode"], "random");
  EXPECT_EQ(j["options"]["modes"], Json({"continuous", "discrete"}));
  EXPECT_EQ(j["options"]["splits"], Json({"easy", "hard", "full"}));
  EXPECT_EQ(j["options"]["settings"], Json({"classical", "ground-truth", "random-walk"}));
  EXPECT_NE(FormatEvalNavigation(r).find("over 3 episodes"), std::string::npos) << FormatEvalNavigation(r);
  r.list_episodes = true;
  j = ResultJson(r);
  ASSERT_EQ(j["episodes"].size(), 3u);
  EXPECT_EQ(j["episodes"][0]["mode"], "random");
  EXPECT_EQ(j["episodes"][0]["setting"], "random-walk");
  EXPECT_EQ(j["episodes"][1]["mode"], "discrete");
  EXPECT_EQ(j["episodes"][1]["split"], "full");
}

TEST(Demo, RunsEndToEnd) {
  testing::TempDir tmp;
  DemoCommand c;
  c.output_dir = tmp.File("demo");
  c.demo.frames = 12;
  const DemoReport r = RunDemo(c);
  // The typed report: the map built, the plan across it, the figures.
  EXPECT_EQ(r.images, tmp.File("demo/images"));
  EXPECT_EQ(r.map.summary.frames, 12u);
  EXPECT_EQ(r.map.map, tmp.File("demo/demo.db"));
  ASSERT_TRUE(r.plan.graph);
  EXPECT_EQ(r.plan.graph->NumNodes(), r.map.summary.nodes);
  ASSERT_EQ(r.plan.plan.status, PlanResult::Status::kFound);
  ASSERT_FALSE(r.plan.plan.nodes.empty());
  EXPECT_EQ(r.plan.graph->nodes[r.plan.plan.nodes.front().value].frame.value, 0u);
  EXPECT_EQ(r.plan.graph->nodes[r.plan.plan.nodes.back().value].frame.value, 11u);
  EXPECT_GT(r.start_object, 0);
  EXPECT_GT(r.goal_object, 0);
  EXPECT_NE(r.start_object, r.goal_object);
  ASSERT_EQ(r.figures.size(), 3u);
  for (const std::string& f : r.figures) EXPECT_FALSE(cv::imread(f).empty()) << f;
  // The JSON and the text are written from it.
  const Json j = ResultJson(r);
  EXPECT_EQ(j["map"]["frames"], 12);
  EXPECT_EQ(j["plan"]["status"], "found");
  EXPECT_EQ(j["plan"]["nodes"][0]["frame"], 0);
  EXPECT_EQ(j["plan"]["nodes"].back()["frame"], 11);
  EXPECT_EQ(j["start_object"], r.start_object);
  EXPECT_EQ(j["figures"], r.figures);
  EXPECT_NE(FormatDemo(r).find("rendered 12 synthetic frames into " + r.images), std::string::npos);
  // Running it again over the same folder replaces the map.
  EXPECT_NO_THROW(RunDemo(c));
}

TEST(Demo, InvalidFramesRejected) {
  DemoCommand c;
  c.demo.frames = 1;
  EXPECT_THROW(RunDemo(c), Error);
}

// The acceptance run on Gardens Point day_left: map, info, plan 0 -> 199,
// draw, and localize day_right images.
TEST(GardensPoint, MapInfoPlanDrawLocalize) {
  ROBOHOP_REQUIRE_SHARED(shared);
  testing::TempDir tmp;
  MapCommand m;
  m.inputs = {shared + "/data/gardens_point/day_left"};
  m.output = tmp.File("gp.db");
  m.progress = false;
  const MapReport mapped = RunMap(m);
  EXPECT_EQ(mapped.added_frames, 200u);
  const InfoReport info = RunInfo({m.output});
  EXPECT_EQ(info.summary.frames, 200u);
  EXPECT_EQ(info.summary.nodes, mapped.summary.nodes);
  EXPECT_GT(info.summary.nodes, 200u * 10);
  EXPECT_GT(info.summary.inter_edges, 200u);
  EXPECT_GT(info.summary.intra_edges, 200u * 10);

  PlanCommand p;
  p.map = m.output;
  p.endpoints.from_frame = 0;
  p.endpoints.to_frame = 199;
  p.draw_path = tmp.File("plan.png");
  const Json plan = ResultJson(RunPlan(p));
  ASSERT_EQ(plan["status"], "found");
  EXPECT_EQ(plan["nodes"][0]["frame"], 0);
  EXPECT_EQ(plan["nodes"].back()["frame"], 199);
  int cost = 0;
  for (const auto& e : plan["edges"]) {
    EXPECT_EQ(e["weight"].get<int>(), e["type"] == "intra" ? 1 : 0);
    cost += e["weight"].get<int>();
  }
  EXPECT_EQ(plan["cost"], cost);
  EXPECT_FALSE(cv::imread(tmp.File("plan.png")).empty());

  LocalizeCommand l;
  l.map = m.output;
  for (int i : {20, 100, 180})
    l.images.push_back(shared + "/data/gardens_point/day_right/" + fmt::format("Image{:03d}.jpg", i));
  l.progress = false;
  const LocalizeReport loc = RunLocalize(l);
  ASSERT_EQ(loc.images.size(), 3u);
  int close = 0;
  const int truth[] = {20, 100, 180};
  for (int i = 0; i < 3; ++i)
    if (loc.images[i].frame && std::abs(static_cast<int>(loc.images[i].frame->value) - truth[i]) <= 5) ++close;
  EXPECT_GE(close, 2);
}

}  // namespace
}  // namespace robohop::cli
