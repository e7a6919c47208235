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
