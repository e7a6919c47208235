// `robohop eval navigation`, `eval yaw` and `navigate`: the JSON contract
// (names the issue fixes), usage and input errors.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/navigation_commands.h"
#include "robohop/cli/cli_test_util.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/rle.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/storage/map_store.h"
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

std::string ReadText(const std::string& path) {
  std::stringstream s;
  s << std::ifstream(path).rdbuf();
  return s.str();
}

sim::WorldOptions SeedOne() {
  sim::WorldOptions o;
  o.seed = 1;
  return o;
}

// A map of world seed 1's teach run (`sim teach` + `map`), made once, and
// its nodes by what they show: objects (the instance most of the mask
// covers is an object; not stuff) and stuff (more than 10% of the frame).
struct SimMap {
  robohop::testing::TempDir dir;
  std::string map;
  std::vector<std::pair<NodeId, int>> objects;  // node, instance id
  std::vector<NodeId> stuff;
  SimMap() {
    map = dir.File("teach.db");
    EXPECT_EQ(RunRobohop("sim teach --seed 1 -o " + dir.File("teach"), dir).code, 0);
    EXPECT_EQ(RunRobohop("map " + dir.File("teach/images") + " -o " + map, dir).code, 0);
    const TopologicalMap m = LoadMap(map);
    const sim::World world = sim::World::Generate(SeedOne());
    for (std::uint32_t f : {30u, 60u}) {
      cv::Mat ids = ReadImageUnchanged(dir.File(fmt::format("teach/instances/{:05d}.png", f)));
      ids.convertTo(ids, CV_32S);
      const auto [first, last] = m.FrameNodes(FrameId(f));
      for (std::uint32_t n = first.value; n < last.value; ++n) {
        const Segment& seg = m.segments[n];
        const double area = static_cast<double>(seg.area) / (m.frames[f].width * m.frames[f].height);
        if (area > 0.1) stuff.push_back(NodeId(n));
        if (area > 0.1 || seg.bbox.width > 0.6 * m.frames[f].width || area < 0.01) continue;
        const cv::Mat mask = DecodeMask(seg.mask);
        std::map<int, int> votes;
        for (int r = 0; r < ids.rows; ++r)
          for (int c = 0; c < ids.cols; ++c)
            if (mask.at<std::uint8_t>(r, c)) ++votes[ids.at<int>(r, c)];
        const int id = std::max_element(votes.begin(), votes.end(),
                                        [](const auto& a, const auto& b) { return a.second < b.second; })->first;
        for (const sim::SimObject& o : world.objects())
          if (o.instance_id == id) objects.push_back({NodeId(n), id});
      }
    }
  }
};

const SimMap& TeachMap() {
  static const SimMap m;
  return m;
}

// The last line of a navigate --json run: the result.
nlohmann::json Result(const CliRun& r) {
  const std::size_t end = r.out.find_last_not_of('\n');
  const std::size_t start = r.out.rfind('\n', end);
  return nlohmann::json::parse(r.out.substr(start == std::string::npos ? 0 : start + 1));
}

// Issue 24.6: a run the step limit ends says so, and how far from the goal
// (geodesic, in the simulator) the robot ended, in text and --json.
TEST(NavigationCli, NavigateSimSaysTheStepLimitEndedItAndTheFinalDistance) {
  const SimMap& m = TeachMap();
  ASSERT_FALSE(m.objects.empty());
  const auto [goal, instance] = m.objects.front();
  const robohop::testing::TempDir tmp;
  const std::string args = "navigate " + m.map + " --sim --seed 1 --goal-node " + std::to_string(goal.value) +
                           " --max-steps 4";
  CliRun r = RunRobohop(args + " --json", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = Result(r);
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["reason"], "step limit");
  EXPECT_EQ(j["max_steps"], 4);
  EXPECT_NE(j["goal_in_world"].get<std::string>().find("(instance " + std::to_string(instance) + ")"),
            std::string::npos)
      << j.dump();
  const sim::World world = sim::World::Generate(SeedOne());
  const auto& p = j["final_pose"];
  const double d = sim::GeodesicField::ToObject(world, instance, sim::RobotOptions{}.radius)
                       .At({p["x"].get<double>(), p["y"].get<double>()});
  ASSERT_TRUE(j["final_distance_m"].is_number()) << j.dump();
  EXPECT_NEAR(j["final_distance_m"].get<double>(), d, 1e-9);
  r = RunRobohop(args, tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("final state " + j["final_state"].get<std::string>() +
                       " (ended by the step limit, --max-steps 4), " + fmt::format("{:.2f}", d) +
                       " m from the goal, "),
            std::string::npos)
      << r.out;
}

// Issue 24.2: a stuff goal is refused at once (exit 1) naming the node, its
// area, the rule and the flag; the flag raised, it is accepted.
TEST(NavigationCli, NavigateRefusesAStuffGoalNamingTheFlag) {
  const SimMap& m = TeachMap();
  ASSERT_FALSE(m.stuff.empty());
  const robohop::testing::TempDir tmp;
  const std::string args = "navigate " + m.map + " --sim --seed 1 --goal-node " + std::to_string(m.stuff[0].value) +
                           " --max-steps 2";
  CliRun r = RunRobohop(args, tmp);
  EXPECT_EQ(r.code, 1);
  for (const std::string part : {"goal node " + std::to_string(m.stuff[0].value) + " (frame ",
                                 std::string("is stuff"), std::string("more than stuff_area_fraction 0.1"),
                                 std::string("--stuff-area-fraction")})
    EXPECT_NE(r.err.find(part), std::string::npos) << part << " in: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // refused before the first step
  r = RunRobohop(args + " --stuff-area-fraction 1 --stuff-width-fraction 1 --json", tmp);
  EXPECT_EQ(r.code, 0) << r.err;
}

// Issue 24.15: --record refuses a folder holding an earlier run unless
// --overwrite, which replaces the run and keeps anything else there.
TEST(NavigationCli, NavigateRecordRefusesToOverwriteAnEarlierRun) {
  const SimMap& m = TeachMap();
  ASSERT_FALSE(m.objects.empty());
  const robohop::testing::TempDir tmp;
  const std::string record = tmp.File("run");
  const std::string args = "navigate " + m.map + " --sim --seed 1 --goal-node " +
                           std::to_string(m.objects.front().first.value) + " --record " + record;
  ASSERT_EQ(RunRobohop(args + " --max-steps 3", tmp).code, 0);
  ASSERT_TRUE(std::filesystem::exists(record + "/frame_00002.png"));
  const std::string before = ReadText(record + "/run.json");
  CliRun r = RunRobohop(args + " --max-steps 1", tmp);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--record: " + record + " is not empty"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(ReadText(record + "/run.json"), before);
  std::ofstream(record + "/notes.txt") << "mine";
  r = RunRobohop(args + " --max-steps 1 --overwrite --json", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(record + "/frame_00002.png"));  // the earlier run's frames are gone
  EXPECT_TRUE(std::filesystem::exists(record + "/frame_00000.png"));
  EXPECT_TRUE(std::filesystem::exists(record + "/notes.txt"));
  EXPECT_EQ(nlohmann::json::parse(ReadText(record + "/run.json"))["frames"], 1);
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
