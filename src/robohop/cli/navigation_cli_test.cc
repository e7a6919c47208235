// `robohop eval navigation`, `eval yaw` and `navigate`: the JSON contract
// (names the issue fixes), usage and input errors.
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/navigation_commands.h"
#include "robohop/cli/cli_test_util.h"
#include "robohop/core/error.h"
#include "robohop/testing/testing.h"

namespace robohop::cli {
namespace {

// Exit code and stdout of the binary (stderr dropped).
int RunNavBinary(const std::string& args, std::string* out) {
  const robohop::testing::TempDir tmp;
  const CliRun r = RunRobohop(args, tmp);
  *out = r.out;
  return r.code;
}

TEST(NavigationCli, EvalNavigationJsonContract) {
  std::string out;
  ASSERT_EQ(RunNavBinary("eval navigation --seeds 3 --episodes 2 --setting random-walk --split easy,hard "
                         "--max-steps 40 --threads 1 --json",
                         &out),
            0);
  const Json r = Json::parse(out);
  for (const char* key : {"success_rate", "spl", "soft_spl", "episodes", "options", "summaries"})
    EXPECT_TRUE(r.contains(key)) << key;
  ASSERT_EQ(r["episodes"].size(), 4u);  // 2 episodes x 2 splits
  for (const Json& e : r["episodes"]) {
    EXPECT_EQ(e["setting"], "random-walk");
    EXPECT_LE(e["steps"].get<int>(), 40);
    EXPECT_EQ(e["success"].get<bool>(), e["final_distance"].get<double>() <= 1.0);
  }
  EXPECT_EQ(r["options"]["max_steps"], 40);
  EXPECT_EQ(r["options"]["seeds"], Json::array({3}));
}

// --trace: one entry per command, each with where the robot was and what
// the discrete controller tracked there.
TEST(NavigationCli, EvalNavigationTraceFollowsEveryCommand) {
  std::string out;
  ASSERT_EQ(RunNavBinary("eval navigation --seeds 3 --episodes 1 --setting ground-truth --mode discrete --split easy "
                         "--max-steps 30 --threads 1 --trace --json",
                         &out),
            0);
  const Json r = Json::parse(out);
  ASSERT_EQ(r["episodes"].size(), 1u);
  const Json& e = r["episodes"][0];
  ASSERT_TRUE(e.contains("trace"));
  const Json& trace = e["trace"];
  const auto steps = e["steps"].get<std::size_t>();
  ASSERT_GE(trace.size(), 1u);
  EXPECT_TRUE(trace.size() == steps || trace.size() == steps + 1) << trace.size() << " vs " << steps;
  EXPECT_NEAR(trace[0]["distance_m"].get<double>(), e["start_distance"].get<double>(), 1e-9);
  bool tracked = false;
  for (const Json& st : trace) {
    for (const char* key : {"pose", "distance_m", "state", "target", "target_frame", "plan_step", "plan_size",
                            "area_ratio", "matches", "best_similarity"})
      EXPECT_TRUE(st.contains(key)) << key;
    if (st["target"].get<long>() >= 0) {
      tracked = true;
      EXPECT_GE(st["target_frame"].get<long>(), 0);
      EXPECT_LT(st["plan_step"].get<std::size_t>(), st["plan_size"].get<std::size_t>());
    }
  }
  EXPECT_TRUE(tracked);
  EXPECT_EQ(trace.back()["state"], e["final_state"]);
  // Without --trace, no trace.
  ASSERT_EQ(RunNavBinary("eval navigation --seeds 3 --episodes 1 --setting random-walk --split easy --max-steps 5 "
                         "--threads 1 --json",
                         &out),
            0);
  EXPECT_FALSE(Json::parse(out)["episodes"][0].contains("trace"));
}

TEST(NavigationCli, EvalYawJsonContract) {
  robohop::testing::TempDir tmp;
  cv::Mat pano(180, 720, CV_8UC3, cv::Scalar(80, 80, 80));
  std::mt19937 rng(3);
  for (int i = 0; i < 24; ++i)
    cv::rectangle(pano, {i * 30, 50 + static_cast<int>(rng() % 60), 14, 40},
                  cv::Scalar(rng() % 256, rng() % 256, rng() % 256), cv::FILLED);
  const std::string path = tmp.File("pano.png");
  ASSERT_TRUE(cv::imwrite(path, pano));
  std::string out;
  ASSERT_EQ(RunNavBinary("eval yaw " + path + " --trials 1 --frames 12 --width 96 --height 72 --max-steps 5 --json",
                         &out),
            0);
  const Json r = Json::parse(out);
  EXPECT_TRUE(r.contains("success_rate"));
  ASSERT_TRUE(r.contains("trials"));
  EXPECT_EQ(r["trials"].size(), 2u);  // one per mode
  EXPECT_EQ(r["map"]["frames"], 12);
  EXPECT_EQ(r["options"]["association"], "descriptor");
  EXPECT_EQ(r["options"]["keypoints"], "none");
  EXPECT_EQ(r["options"]["retriangulate"], false);
  // The map's association and the planning graph are the user's: keypoint
  // association adds the keypoint links to Eq. 1's edges (either = union).
  ASSERT_EQ(RunNavBinary("eval yaw " + path + " --trials 1 --frames 12 --width 96 --height 72 --max-steps 5 "
                         "--keypoints orb --keypoint-model homography --association either --retriangulate true --json",
                         &out),
            0);
  const Json k = Json::parse(out);
  EXPECT_EQ(k["options"]["association"], "either");
  EXPECT_EQ(k["options"]["keypoints"], "orb");
  EXPECT_EQ(k["options"]["keypoint_model"], "homography");
  EXPECT_EQ(k["options"]["retriangulate"], true);
  EXPECT_GE(k["map"]["edges"].get<int>(), r["map"]["edges"].get<int>());
  // Their rules are the build's: keypoint association without keypoints is refused.
  EXPECT_EQ(RunNavBinary("eval yaw " + path + " --association keypoints --json", &out), 2);
  // Any controller option by name, after the command's own flags.
  ASSERT_EQ(RunNavBinary("eval yaw " + path + " --trials 1 --frames 12 --width 96 --height 72 --max-steps 5 "
                         "--goal-frame-views true --controller continuous.tau=2.5,continuous.goal_align_views=false "
                         "--controller discrete.goal_align_min_matches=4 --json",
                         &out),
            0);
  const Json c = Json::parse(out);
  EXPECT_EQ(c["options"]["continuous"]["tau"], 2.5);
  EXPECT_EQ(c["options"]["continuous"]["goal_align_views"], false);
  EXPECT_EQ(c["options"]["discrete"]["goal_align_min_matches"], 4);
  const robohop::testing::TempDir run_dir;
  for (const char* bad : {"continuous.tauu=1", "continuous.gain=-1", "discrete.done_frames=1.5", "tau",
                          "continuous.goal_lock=maybe"}) {
    const CliRun r = RunRobohop("eval yaw " + path + " --controller " + bad, run_dir);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find("--controller"), std::string::npos) << bad << ": " << r.err;
  }
}

TEST(NavigationCli, BadInputAndUsage) {
  std::string out;
  EXPECT_EQ(RunNavBinary("eval navigation --split medium", &out), 2);           // usage
  EXPECT_EQ(RunNavBinary("eval navigation --seeds 5-1 --json", &out), 1);      // bad input
  EXPECT_EQ(RunNavBinary("eval yaw /nonexistent/pano.png --json", &out), 1);
  EXPECT_EQ(RunNavBinary("navigate /nonexistent/map.db --goal-node 0 --sim", &out), 1);
  NavigateCommand c;
  c.map = "/nonexistent/map.db";
  EXPECT_THROW(RunNavigate(c), Error);  // no source given
}

}  // namespace
}  // namespace robohop::cli
