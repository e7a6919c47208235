// Issue 25, one simulated robot: `navigate --sim` drives the robot that
// `eval navigation` drives (simulation::SimRobot: camera, unicycle, bumper reflex).
// On the same episode (world seed, the map eval navigation made, its goal
// set and start, the controller) the two entry points give the same
// commands and the same poses, step for step, bumps included.
#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robohop/cli/cli_test_util.h"
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/evaluation/navigation_eval_world.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/testing.h"

namespace robohop::cli {
namespace {

constexpr std::uint32_t kSeed = 3;

// Episode 0 of world seed 3, easy split, the classical setting (it bumps
// into things in both modes).
NavigationEvalOptions OneEpisode(const std::string& mode) {
  NavigationEvalOptions o;
  o.seeds = {kSeed};
  o.episodes = 1;
  o.settings = {NavigationSetting::kClassical};
  o.modes = {fields::ParseEnum<navigation::ControllerMode>(mode, "mode")};
  o.splits = {NavigationSplit::kEasy};
  o.max_steps = 150;
  o.threads = 1;
  o.trace = true;
  o.camera.width = 160;  // keeps the test fast; navigate's camera is the map's frame size
  o.camera.height = 120;
  return o;
}

bool SamePose(const nlohmann::json& got, const simulation::Pose2D& want) {
  return got.at("x").get<double>() == want.x && got.at("y").get<double>() == want.y &&
         got.at("yaw").get<double>() == want.yaw;
}

TEST(NavigateSim, DrivesTheRobotOfEvalNavigationStepForStep) {
  const robohop::testing::TempDir tmp;
  // The map eval navigation makes of the seed's teach run, as a file for navigate.
  const std::string map = tmp.File("seed3.db");
  SaveNewMap(internal::PrepareSeed(kSeed, OneEpisode("continuous"), true, false)->classical->map(), map);
  for (const char* mode : {"continuous", "discrete"}) {
    SCOPED_TRACE(mode);
    const NavigationEvalResult r = EvaluateNavigation(OneEpisode(mode));
    ASSERT_EQ(r.episodes.size(), 1u);
    const NavigationEpisode& e = r.episodes[0];
    ASSERT_GT(e.collisions, 0) << "the episode should bump, so that the bumper reflex is part of it";
    ASSERT_GE(e.trace.size(), static_cast<std::size_t>(e.steps));
    std::string goals;
    for (const std::uint32_t n : e.goal_node_ids) {
      if (!goals.empty()) goals += ',';
      goals += std::to_string(n);
    }
    // --max-steps: one frame per command eval navigation's controller gave
    // (it stops at the success region before rendering; navigate does not).
    const CliRun run = RunRobohop(fmt::format("navigate {} --sim --seed {} --goal-node {} --start={},{},{} --mode {} "
                                              "--max-steps {} --json",
                                              map, kSeed, goals, e.start.x, e.start.y, e.start.yaw, mode,
                                              e.trace.size()),
                                  tmp);
    ASSERT_EQ(run.code, 0) << run.err;
    std::vector<nlohmann::json> lines;
    std::istringstream in(run.out);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
    ASSERT_EQ(lines.size(), e.trace.size() + 1);  // a line per frame, then the result
    for (std::size_t i = 0; i < e.trace.size(); ++i) {
      const nlohmann::json& l = lines[i];
      // After the command: where eval navigation's robot was after it (a
      // final command is not driven in either).
      const simulation::Pose2D& want = e.trajectory[std::min(i + 1, e.trajectory.size() - 1)];
      if (l["state"].get<std::string>() != e.trace[i].state || l["v"].get<double>() != e.trace[i].v ||
          l["omega"].get<double>() != e.trace[i].omega || !SamePose(l["pose"], want)) {
        ADD_FAILURE() << "step " << i << " differs (the first that does): navigate " << l.dump()
                      << "; eval navigation: state " << e.trace[i].state << " v " << e.trace[i].v << " omega "
                      << e.trace[i].omega << " then pose (" << want.x << ", " << want.y << ", " << want.yaw << ")";
        break;
      }
    }
    const nlohmann::json& result = lines.back();
    EXPECT_TRUE(SamePose(result["final_pose"], e.end)) << result.dump();
    EXPECT_EQ(result["collisions"].get<int>(), e.collisions);
    EXPECT_EQ(result.at("goal_nodes").size(), e.goal_node_ids.size());
  }
}

}  // namespace
}  // namespace robohop::cli
