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
  const Json r = RunDemo(c);
  EXPECT_EQ(r["map"]["frames"], 12);
  EXPECT_EQ(r["plan"]["status"], "found");
  EXPECT_EQ(r["plan"]["nodes"][0]["frame"], 0);
  EXPECT_EQ(r["plan"]["nodes"].back()["frame"], 11);
  for (const auto& f : r["figures"]) EXPECT_FALSE(cv::imread(f.get<std::string>()).empty()) << f;
  EXPECT_FALSE(FormatDemo(r).empty());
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
  RunMap(m);
  const Json info = RunInfo({m.output});
  EXPECT_EQ(info["frames"], 200);
  EXPECT_GT(info["nodes"].get<int>(), 200 * 10);
  EXPECT_GT(info["inter_edges"].get<int>(), 200);
  EXPECT_GT(info["intra_edges"].get<int>(), 200 * 10);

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
  const Json loc = RunLocalize(l);
  ASSERT_EQ(loc["images"].size(), 3u);
  int close = 0;
  const int truth[] = {20, 100, 180};
  for (int i = 0; i < 3; ++i)
    if (!loc["images"][i]["frame"].is_null() &&
        std::abs(loc["images"][i]["frame"].get<int>() - truth[i]) <= 5) ++close;
  EXPECT_GE(close, 2);
}

}  // namespace
}  // namespace robohop::cli
