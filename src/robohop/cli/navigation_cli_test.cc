// `robohop eval navigation`, `eval yaw` and `navigate`: the JSON contract
// (names the issue fixes), usage and input errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <type_traits>

#include <fmt/format.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/cli/navigation_commands.h"
#include "robohop/cli/cli_test_util.h"
#include "robohop/cli/flags.h"
#include "robohop/core/fields.h"
#include "robohop/core/options_json.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/rle.h"
#include "robohop/export/export.h"
#include "robohop/cli/sim_commands.h"
#include "robohop/server/http_server.h"
#include "robohop/evaluation/association_eval.h"
#include "robohop/evaluation/localization_eval.h"
#include "robohop/evaluation/navigation_eval.h"
#include "robohop/evaluation/yaw_eval.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/pano/pano.h"
#include "robohop/queries/answer.h"
#include "robohop/simulation/demo_sequence.h"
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

simulation::WorldOptions SeedOne() {
  simulation::WorldOptions o;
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
    const simulation::World world = simulation::World::Generate(SeedOne());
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
        for (const simulation::SimObject& o : world.objects())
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

// A teach run's poses.json that is JSON but not of the shape `sim teach`
// writes (a pose that is no object) leaves the goal's place in the world
// unknown, saying so; the run itself still succeeds (each test is its own
// process: the fixture's folder is this test's to spoil).
TEST(NavigationCli, NavigateSimGoalInWorldUnknownForAMalformedPosesJson) {
  const SimMap& m = TeachMap();
  ASSERT_FALSE(m.objects.empty());
  {
    std::ofstream out(m.dir.File("teach/poses.json"));
    out << R"({"world": {"seed": 1}, "poses": [1, "x"]})";
  }
  const robohop::testing::TempDir tmp;
  const CliRun r = RunRobohop("navigate " + m.map + " --sim --seed 1 --goal-node " +
                                  std::to_string(m.objects.front().first.value) + " --max-steps 1 --json",
                              tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = Result(r);
  EXPECT_EQ(j["goal_in_world"].get<std::string>().rfind("unknown: ", 0), 0u) << j.dump();
  EXPECT_NE(j["goal_in_world"].get<std::string>().find("poses.json"), std::string::npos) << j.dump();
  EXPECT_TRUE(j["final_distance_m"].is_null()) << j.dump();
}

// The same for the goal image's instance PNG that is no image.
TEST(NavigationCli, NavigateSimGoalInWorldUnknownForACorruptInstanceImage) {
  const SimMap& m = TeachMap();
  ASSERT_FALSE(m.objects.empty());
  const NodeId goal = m.objects.front().first;
  const std::uint32_t frame = LoadMap(m.map).nodes[goal.value].frame.value;
  const std::string ids = m.dir.File(fmt::format("teach/instances/{:05d}.png", frame));
  ASSERT_TRUE(std::filesystem::exists(ids)) << ids;
  std::ofstream(ids, std::ios::trunc) << "not a png";
  const robohop::testing::TempDir tmp;
  const CliRun r = RunRobohop(
      "navigate " + m.map + " --sim --seed 1 --goal-node " + std::to_string(goal.value) + " --max-steps 1 --json", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = Result(r);
  EXPECT_EQ(j["goal_in_world"].get<std::string>().rfind("unknown: ", 0), 0u) << j.dump();
  EXPECT_TRUE(j["final_distance_m"].is_null()) << j.dump();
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
  const simulation::World world = simulation::World::Generate(SeedOne());
  const auto& p = j["final_pose"];
  const double d = simulation::GeodesicField::ToObject(world, instance, simulation::RobotOptions{}.radius)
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

// navigate --json's lines are the report module's typed step, as the ROS
// status: in discrete mode the localized frame is the frame of the plan
// node tracked (before, the lines had none in discrete mode while the ROS
// status had it).
TEST(NavigationCli, NavigateDiscreteLinesLocalizeAtTheTrackedNodesFrame) {
  const SimMap& m = TeachMap();
  ASSERT_FALSE(m.objects.empty());
  const robohop::testing::TempDir tmp;
  const CliRun r = RunRobohop("navigate " + m.map + " --sim --seed 1 --mode discrete --goal-node " +
                                  std::to_string(m.objects.front().first.value) + " --max-steps 20 --json",
                              tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const TopologicalMap map = LoadMap(m.map);
  std::istringstream lines(r.out);
  int tracked = 0;
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (!j.contains("frame") || !j.contains("target_node")) continue;
    ++tracked;
    ASSERT_TRUE(j.contains("localized_frame")) << line;
    EXPECT_EQ(j["localized_frame"].get<std::uint32_t>(),
              map.nodes[j["target_node"].get<std::uint32_t>()].frame.value) << line;
  }
  EXPECT_GT(tracked, 0) << r.out;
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
  EXPECT_EQ(RunNavBinary("eval navigation --seeds 5-1 --json", &out), 2);      // usage: the declared list's parse
  EXPECT_EQ(RunNavBinary("eval yaw /nonexistent/pano.png --json", &out), 1);
  EXPECT_EQ(RunNavBinary("navigate /nonexistent/map.db --goal-node 0 --sim", &out), 1);
  NavigateCommand c;
  c.map = "/nonexistent/map.db";
  EXPECT_THROW(RunNavigate(c), Error);  // no source given
}

// Issue 25 acceptance: every declared field of the controller and
// navigation-map options (Describe) reaches each front end under its name:
// --controller NAME=VALUE sets it (to a value other than its default), the
// `navigate` command has its flag (navigation map), and the --json echoes
// of eval navigation and eval yaw list it. (Python: test_options.py; ROS:
// bridges_test.cc.)

// A valid value other than the field's default, as text.
template <class T>
std::string AnotherValue(const T& v, const fields::Spec& spec) {
  const fields::Range& range = spec.range;
  if constexpr (fields::kIsText<T>) {
    for (const std::string& c : fields::SplitChoices(spec.choices))
      if (c != v) return c;
    return v + "x";
  } else if constexpr (fields::kIsTextList<T>) {
    return v.size() == 2 && v[0] == "a" ? "b,c" : "a,b";
  } else if constexpr (fields::kIsList<T>) {  // one item, other than the first: another list
    using E = typename fields::ListOf<T>::element;
    return AnotherValue(v.empty() ? E{} : static_cast<E>(v[0]), spec);
  } else if constexpr (fields::IsOptionalEnum<T>::value) {
    for (const auto& n : EnumNames(typename T::value_type{}))
      if (!v || n.value != *v) return n.name;
    return "unreachable";
  } else if constexpr (std::is_enum_v<T>) {
    for (const auto& n : EnumNames(T{}))
      if (n.value != v) return n.name;
    return "unreachable";
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "false" : "true";
  } else if constexpr (fields::IsOptional<T>::value) {
    return v ? "none" : "0.5";
  } else if constexpr (std::is_integral_v<T>) {
    if (range.Contains(static_cast<double>(v) + 1)) return std::to_string(v + 1);
    if (range.Contains(static_cast<double>(v) - 1)) return std::to_string(v - 1);
    return fields::ValueText(static_cast<T>(range.lo));  // a default outside the range (bench's 0: not given)
  } else {
    for (double x : {v * 0.5, v + 0.01, v - 0.01, 0.5})
      if (range.Contains(x) && x != v) return fields::ValueText(static_cast<T>(x));
    return "unreachable";
  }
}

template <class S>
std::string FieldText(S options, const std::string& name) {
  std::string out = "(no field " + name + ")";
  fields::ForEachField(options, [&](const std::string& n, auto& member, const fields::Spec&) {
    if (n == name) out = fields::ValueText(member);
  });
  return out;
}

// The value at a dotted name in a JSON object ("continuous.tau").
const Json* JsonAt(const Json& j, const std::string& name) {
  const Json* at = &j;
  std::size_t from = 0;
  for (std::size_t dot = name.find('.'); ; dot = name.find('.', from)) {
    const std::string key = name.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (!at->is_object() || !at->contains(key)) return nullptr;
    at = &(*at)[key];
    if (dot == std::string::npos) return at;
    from = dot + 1;
  }
}

std::string Kebab(std::string name) {
  std::replace(name.begin(), name.end(), '_', '-');
  return "--" + name;
}

// Each declared field of S, given by its derived flag (DerivedFlagName) a
// value other than its default on an app that `add` fills as the commands
// do, is set to that value. Returns the number of fields.
template <class S, class Add>
int ExpectEveryFieldSetByItsFlag(const std::string& what, Add add, const S& defaults = S{}) {
  int n = 0;
  S walk = defaults;
  fields::ForEachField(walk, [&](const std::string& name, auto& member, const fields::Spec& spec) {
    ++n;
    const std::string value = AnotherValue(member, spec);
    const std::string flag = DerivedFlagName("", name);
    S o = defaults;
    CLI::App app;
    add(app, o);
    const CLI::Option* option = app.get_option_no_throw(flag);
    if (option == nullptr) {
      ADD_FAILURE() << what << ": no flag " << flag << " for " << name;
      return;
    }
    const bool bare = option->get_expected_max() == 0;  // a switch: sets true
    if (bare && value != "true") {
      ADD_FAILURE() << what << ": " << flag << " is a switch but its field's default is not false";
      return;
    }
    try {
      app.parse(bare ? std::vector<std::string>{flag} : std::vector<std::string>{value, flag});  // parsed from the back
    } catch (const CLI::Error& e) {
      ADD_FAILURE() << what << ": " << flag << " " << value << ": " << e.what();
      return;
    }
    EXPECT_EQ(FieldText(o, name), value) << what << ": " << flag << " " << value;
    EXPECT_NE(FieldText(o, name), FieldText(defaults, name)) << name << ": value is the default";
  });
  return n;
}

// An evaluation command's declared options S (evaluation/*.h): `add` (the
// command's AddDeclaredFlags call) sets each field by its derived flag, the
// command's --help lists each derived flag and alias, and a value just out
// of each bounded field's range, given to `command` (with `args`, the
// required ones), is a usage error (exit 2) naming the flag.
template <class S, class Add>
void ExpectEvalFlags(const std::string& command, const std::string& args, Add add, int expected_fields) {
  EXPECT_EQ(ExpectEveryFieldSetByItsFlag<S>(command + " flags", add), expected_fields) << command;
  std::string help;
  RunNavBinary(command + " --help", &help);
  S walk;
  fields::ForEachField(walk, [&](const std::string& name, auto& member, const fields::Spec& spec) {
    std::vector<std::string> flags{DerivedFlagName("", name)};
    if (*spec.alias) flags.push_back(DerivedFlagName("", spec.alias));
    for (const std::string& flag : flags) {
      EXPECT_TRUE(help.find(flag + " ") != std::string::npos || help.find(flag + "\n") != std::string::npos)
          << command << " has no " << flag;
      using T = std::remove_cvref_t<decltype(member)>;
      if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
        if (!spec.range.Bounded()) continue;
        const double bad = std::isfinite(spec.range.lo) ? spec.range.lo - 1 : spec.range.hi + 1;
        const robohop::testing::TempDir tmp;
        const CliRun r =
            RunRobohop(command + " " + args + " " + flag + " " + fields::ValueText(static_cast<T>(bad)), tmp);
        EXPECT_EQ(r.code, 2) << command << " " << flag << " " << bad << ": " << r.err;
        EXPECT_NE(r.err.find(flag + ": must be"), std::string::npos) << command << " " << flag << ": " << r.err;
      }
    }
  });
}

TEST(OptionsFrontEnds, EveryDeclaredFieldIsReachableByItsName) {
  // The derived flags (--continuous-tau, --layers, ...) of navigate, eval
  // navigation and eval yaw: AddNavigatorFlags and AddNavigationMapFlags
  // set each field, and each command's --help lists every one.
  EXPECT_EQ(ExpectEveryFieldSetByItsFlag<navigation::NavigatorOptions>(
                "controller flags", [](CLI::App& app, navigation::NavigatorOptions& o) { AddNavigatorFlags(app, o); }),
            20 + 17 + 4);
  EXPECT_EQ(ExpectEveryFieldSetByItsFlag<navigation::NavigationMapOptions>(
                "navigation map flags",
                [](CLI::App& app, navigation::NavigationMapOptions& o) { AddNavigationMapFlags(app, o); }),
            7);
  for (const std::string command : {"navigate", "eval navigation", "eval yaw"}) {
    std::string help;
    RunNavBinary(command + " --help", &help);
    for (const std::string& name : fields::Names<navigation::NavigatorOptions>())
      EXPECT_NE(help.find(DerivedFlagName("", name) + " "), std::string::npos)
          << command << " has no " << DerivedFlagName("", name);
  }
  // Map build options: AddBuildFlags (map, eval localization, eval
  // association) sets every field by its derived flag, and those commands
  // list each derived flag and today's name (Spec::alias).
  EXPECT_EQ(ExpectEveryFieldSetByItsFlag<MapBuildOptions>("map build flags",
                                                          [](CLI::App& app, MapBuildOptions& o) { AddBuildFlags(app, o); }),
            static_cast<int>(fields::Names<MapBuildOptions>().size()));
  std::vector<std::string> build_flags;
  MapBuildOptions walk;
  fields::ForEachField(walk, [&](const std::string& name, auto&, const fields::Spec& spec) {
    build_flags.push_back(DerivedFlagName("", name));
    if (*spec.alias) build_flags.push_back(DerivedFlagName("", spec.alias));
  });
  for (const std::string command : {"map", "eval localization", "eval association"}) {
    std::string help;
    RunNavBinary(command + " --help", &help);
    for (const std::string& flag : build_flags)
      EXPECT_TRUE(help.find(flag + " ") != std::string::npos || help.find(flag + "\n") != std::string::npos)
          << command << " has no " << flag;
  }
  // The evaluation commands' own options (evaluation/*.h).
  ExpectEvalFlags<LocalizationEvalOptions>(
      "eval localization", "--map-images m --query-images q",
      [](CLI::App& app, LocalizationEvalOptions& o) { AddDeclaredFlags(app, o, {.name_fields = true}); }, 10);
  ExpectEvalFlags<AssociationEvalOptions>(
      "eval association", "dataset", [](CLI::App& app, AssociationEvalOptions& o) { AddDeclaredFlags(app, o); }, 2);
  ExpectEvalFlags<YawEvalOptions>(
      "eval yaw", "pano.png",
      [](CLI::App& app, YawEvalOptions& o) {
        AddDeclaredFlags(app, o, {.switches = {"trace"}, .name_fields = true});
      },
      7);
  ExpectEvalFlags<NavigationEvalOptions>(
      "eval navigation", "--seeds 1",
      [](CLI::App& app, NavigationEvalOptions& o) {
        AddDeclaredFlags(app, o, {.switches = {"trace"}, .name_fields = true});
      },
      16);  // ... change, change_seed, change_maps, shard
  // The options declared for the commands that had CLI11 range checks
  // (issue 25): the viewer's server and API, export, bench, navigate's run,
  // sim topdown's drawing, map's --every, eval localization's plot, the
  // worker threads of image processing, eval yaw's mapping turn.
  auto declared = [](CLI::App& app, auto& o) { AddDeclaredFlags(app, o); };
  ExpectEvalFlags<server::ServerOptions>("serve", "m.db", declared, 11);
  ExpectEvalFlags<server::ViewerOptions>("serve", "m.db", declared, 4);
  ExpectEvalFlags<ExportOptions>("export", "m.db", declared, 1);
  ExpectEvalFlags<BenchCommand>("bench", "", declared, 5);
  ExpectEvalFlags<NavigateCommand>("navigate", "m.db", declared, 1);
  ExpectEvalFlags<SimTopDownCommand>("sim topdown", "-o top.png", declared, 1);
  ExpectEvalFlags<MapCommand>("map", "-o m.db", declared, 1);
  ExpectEvalFlags<EvalLocalizationCommand>("eval localization", "--map-images m --query-images q", declared, 2);
  for (const auto& [command, args] : std::vector<std::pair<std::string, std::string>>{
           {"map", "-o m.db"},
           {"localize", "m.db q.png"},
           {"eval localization", "--map-images m --query-images q"},
           {"eval association", "dataset"}})
    ExpectEvalFlags<WorkerOptions>(command, args, declared, 1);
  ExpectEvalFlags<PanoSplitOptions>("eval yaw", "pano.png", declared, 6);
  {
    // draw plan: the panorama image's field of view, PanoSplitOptions::fov_deg
    // as --pano-fov-deg and today's --pano-fov; plan --mode by PlanMode's names.
    std::string help;
    RunNavBinary("draw plan --help", &help);
    EXPECT_NE(help.find("--pano-fov-deg FLOAT=90"), std::string::npos) << help;
    EXPECT_NE(help.find("--pano-fov FLOAT=90"), std::string::npos) << help;
    robohop::testing::TempDir tmp;
    CliRun bad = RunRobohop("draw plan m.db -o p.png --pano-fov 180", tmp);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--pano-fov: must be in [1, 170], got 180"), std::string::npos) << bad.err;
    RunNavBinary("plan --help", &help);
    EXPECT_NE(help.find("--mode " + fields::EnumChoices<PlanMode>() + "=intra-dt"), std::string::npos) << help;
    bad = RunRobohop("plan m.db --mode sideways", tmp);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--mode: intra-dt, intra-all or da-all, got 'sideways'"), std::string::npos) << bad.err;
    bad = RunRobohop("export m.db --format csv", tmp);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--format: graphml, edgelist or npz, got 'csv'"), std::string::npos) << bad.err;
  }
  // The simulator's options (simulation/indoor_world.h): sim teach takes
  // every field of the world, camera and teach options, sim topdown the
  // world's and the teach run's, eval navigation the camera's and the
  // unicycle's, each by its derived flag and today's name.
  auto sim_flags = [](auto options) {
    std::vector<std::string> flags;
    fields::ForEachField(options, [&](const std::string& name, auto&, const fields::Spec& spec) {
      flags.push_back(DerivedFlagName("", name));
      if (*spec.alias) flags.push_back(DerivedFlagName("", spec.alias));
    });
    return flags;
  };
  for (const std::string command : {"sim teach", "sim topdown", "eval navigation"}) {
    std::vector<std::string> flags;
    if (command != "eval navigation") {
      flags = sim_flags(simulation::WorldOptions{});
      for (const std::string& f : sim_flags(simulation::TeachOptions{})) flags.push_back(f);
    }
    if (command != "sim topdown")
      for (const std::string& f : sim_flags(simulation::CameraOptions{})) flags.push_back(f);
    if (command == "eval navigation")  // the unicycle's, --robot-<field>
      for (const std::string& name : fields::Names<simulation::RobotOptions>())
        flags.push_back(DerivedFlagName("robot", name));
    std::string help;
    RunNavBinary(command + " --help", &help);
    for (const std::string& flag : flags)
      EXPECT_TRUE(help.find(flag + " ") != std::string::npos || help.find(flag + "\n") != std::string::npos)
          << command << " has no " << flag;
  }
  // `pano`: every PanoSplitOptions field by its derived flag (and today's
  // name, Spec::alias, in --help), each given a value other than its
  // default in one run; the split written (pano.json) has each. A value out
  // of range is refused at parse naming the flag (exit 2).
  {
    std::string help;
    RunNavBinary("pano --help", &help);
    std::string args;
    PanoSplitOptions walk;
    int n = 0;
    fields::ForEachField(walk, [&](const std::string& name, auto& member, const fields::Spec& spec) {
      ++n;
      std::vector<std::string> flags{DerivedFlagName("", name)};
      if (*spec.alias) flags.push_back(DerivedFlagName("", spec.alias));
      for (const std::string& flag : flags)
        EXPECT_TRUE(help.find(flag + " ") != std::string::npos) << "pano has no " << flag;
      args += " " + DerivedFlagName("", name) + " " + AnotherValue(member, spec);
    });
    EXPECT_EQ(n, 6);
    robohop::testing::TempDir tmp;
    cv::Mat image(64, 128, CV_8UC3, cv::Scalar(80, 120, 160));
    cv::rectangle(image, {20, 10, 30, 30}, cv::Scalar(200, 40, 40), cv::FILLED);
    ASSERT_TRUE(cv::imwrite(tmp.File("pano.png"), image));
    const CliRun r = RunRobohop("pano " + tmp.File("pano.png") + " -o " + tmp.File("split") + args + " --json", tmp);
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    const PanoSplit split = ReadPanoSplit(tmp.File("split/pano.json"));
    ASSERT_FALSE(split.views.empty());
    PanoSplitOptions got;
    got.frames = static_cast<int>(split.views.size());
    got.fov_deg = split.views[0].fov_deg;
    got.width = split.views[0].width;
    got.height = split.views[0].height;
    got.pitch_deg = split.views[0].pitch_deg;
    got.first_yaw_deg = split.views[0].yaw_deg;
    fields::ForEachField(walk, [&](const std::string& name, auto& member, const fields::Spec& spec) {
      EXPECT_EQ(FieldText(got, name), AnotherValue(member, spec)) << "pano " << DerivedFlagName("", name);
    });
    const CliRun bad = RunRobohop("pano " + tmp.File("pano.png") + " -o " + tmp.File("bad") + " --fov 180", tmp);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--fov: must be in [1, 170], got 180"), std::string::npos) << bad.err;
  }
  // `demo`: every DemoSequenceOptions field by its derived flag, each given
  // a value other than its default in one run; the images written are the
  // sequence of those options, pixel for pixel. Out of range: exit 2, named.
  {
    std::string help;
    RunNavBinary("demo --help", &help);
    std::string args;
    simulation::DemoSequenceOptions walk, expected;
    int n = 0;
    fields::ForEachField(walk, [&](const std::string& name, auto& member, const fields::Spec& spec) {
      ++n;
      EXPECT_TRUE(help.find(DerivedFlagName("", name) + " ") != std::string::npos) << "demo has no " << name;
      args += " " + DerivedFlagName("", name) + " " + AnotherValue(member, spec);
      fields::SetByName(expected, name, AnotherValue(member, spec));
    });
    EXPECT_EQ(n, 5);
    robohop::testing::TempDir tmp;
    const CliRun r = RunRobohop("demo -o " + tmp.File("demo") + args + " --json", tmp);
    ASSERT_EQ(r.code, 0) << args << ": " << r.err;
    const std::vector<cv::Mat> images = simulation::RenderDemoSequence(expected);
    EXPECT_EQ(r.Json()["map"]["frames"], images.size());
    for (std::size_t i : {std::size_t{0}, images.size() - 1}) {
      const cv::Mat written = cv::imread(tmp.File(fmt::format("demo/images/frame_{:03d}.png", i)));
      ASSERT_EQ(written.size(), images[i].size()) << args;
      EXPECT_EQ(cv::norm(written, images[i], cv::NORM_INF), 0) << "demo" << args << ": frame " << i;
    }
    const CliRun bad = RunRobohop("demo -o " + tmp.File("bad") + " --objects 0", tmp);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--objects: must be in [1, 256], got 0"), std::string::npos) << bad.err;
  }
  // `query`: QueryRequest with its group llm (LlmOptions, one declaration):
  // every field by its derived flag as model_table.cc adds them, listed in
  // query --help with today's --llm and --llm-timeout; the LLM timeout's
  // range (0, 3600] refused at parse naming the flag.
  {
    EXPECT_EQ(ExpectEveryFieldSetByItsFlag<QueryRequest>(
                  "query flags",
                  [](CLI::App& app, QueryRequest& o) {
                    AddDeclaredFlags(app, o, {.aliases = {{"llm.url", "--llm"}, {"llm.timeout_s", "--llm-timeout"}},
                                              .switches = {"plain"}});
                  }),
              3 + 4);
    std::string help;
    RunNavBinary("query --help", &help);
    std::vector<std::string> flags{"--llm", "--llm-timeout"};
    for (const std::string& name : fields::Names<QueryRequest>()) flags.push_back(DerivedFlagName("", name));
    for (const std::string& flag : flags)
      EXPECT_TRUE(help.find(flag + " ") != std::string::npos) << "query has no " << flag;
    robohop::testing::TempDir tmp;
    const CliRun bad = RunRobohop("query m.db chair --llm-timeout 5000", tmp);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.err.find("--llm-timeout: must be in (0, 3600], got 5000"), std::string::npos) << bad.err;
  }
  // --controller: every NavigatorOptions field, parsed as the CLI parses it.
  navigation::NavigatorOptions defaults;
  int fields_seen = 0;
  fields::ForEachField(defaults, [&](const std::string& name, auto& member, const fields::Spec& spec) {
    ++fields_seen;
    const std::string value = AnotherValue(member, spec);
    navigation::NavigatorOptions o;
    CLI::App app;
    AddControllerFlag(app, o);
    try {
      app.parse(std::vector<std::string>{name + "=" + value, "--controller"});  // CLI11 parses in reverse
    } catch (const CLI::Error& e) {
      ADD_FAILURE() << "--controller " << name << "=" << value << ": " << e.what();
      return;
    }
    EXPECT_EQ(FieldText(o, name), value) << "--controller " << name << "=" << value;
    EXPECT_NE(FieldText(o, name), FieldText(navigation::NavigatorOptions{}, name)) << name << ": value is the default";
  });
  EXPECT_EQ(fields_seen, 20 + 17 + 4);  // continuous, discrete, navigator's own (count them when adding)
  // Navigation map options: the flags, --kebab-name, of every command that
  // makes a navigation map (what `robohop options` says sets them).
  for (const std::string command : {"navigate", "eval navigation", "eval yaw"}) {
    std::string help;
    RunNavBinary(command + " --help", &help);
    for (const std::string& name : fields::Names<navigation::NavigationMapOptions>())
      EXPECT_NE(help.find(Kebab(name) + " "), std::string::npos) << command << " has no " << Kebab(name);
  }
  // The --json echoes: every field of both structs, under its name.
  std::string out;
  ASSERT_EQ(RunNavBinary("eval navigation --seeds 3 --episodes 1 --setting random-walk --split easy --max-steps 5 "
                         "--threads 1 --json",
                         &out),
            0);
  const Json nav_eval = Json::parse(out)["options"];
  robohop::testing::TempDir tmp;
  cv::Mat pano(180, 720, CV_8UC3, cv::Scalar(80, 80, 80));
  for (int i = 0; i < 24; ++i)
    cv::rectangle(pano, {i * 30, 60 + (i * 7) % 50, 14, 40}, cv::Scalar(40 * (i % 6), 255 - 9 * i, 30 * (i % 8)),
                  cv::FILLED);
  const std::string path = tmp.File("pano.png");
  ASSERT_TRUE(cv::imwrite(path, pano));
  ASSERT_EQ(RunNavBinary("eval yaw " + path + " --trials 1 --frames 12 --width 96 --height 72 --max-steps 3 --json",
                         &out),
            0);
  const Json yaw = Json::parse(out)["options"];
  for (const Json* echo : {&nav_eval, &yaw}) {
    const char* what = echo == &yaw ? "eval yaw --json" : "eval navigation --json";
    for (const std::string& name : fields::Names<navigation::NavigatorOptions>())
      EXPECT_NE(JsonAt(*echo, name), nullptr) << what << " has no " << name;
    for (const std::string& name : fields::Names<navigation::NavigationMapOptions>())
      EXPECT_NE(JsonAt(*echo, name), nullptr) << what << " has no " << name;
  }
  // eval yaw's own settings are echoed (the values yaw_eval.cc sets).
  EXPECT_TRUE(yaw["discrete"].contains("done_area_ratio"));
  EXPECT_TRUE(yaw["discrete"].contains("done_frames"));
  EXPECT_TRUE(yaw["continuous"].contains("stall_counts_track_steps"));
}

TEST(OptionsFrontEnds, OptionsCommandListsRangeDefaultAndDoc) {
  std::string out;
  ASSERT_EQ(RunNavBinary("options --json", &out), 0);
  const Json r = Json::parse(out);
  std::map<std::string, Json> by_name;
  for (const Json& o : r["options"]) by_name[o["name"].get<std::string>()] = o;
  EXPECT_EQ(by_name.size(), fields::Names<navigation::NavigatorOptions>().size() +
                                fields::Names<navigation::NavigationMapOptions>().size());
  ASSERT_TRUE(by_name.count("continuous.tau"));
  EXPECT_EQ(by_name["continuous.tau"]["default"], "6");  // NavigatorOptions' default, not ContinuousOptions'
  EXPECT_EQ(by_name["continuous.tau"]["range"], ">= 0");
  EXPECT_EQ(by_name["layers"]["range"], "[0, 8]");
  EXPECT_EQ(by_name["navigator.start_threshold"]["default"], "none");
  EXPECT_FALSE(by_name["discrete.done_frames"]["doc"].get<std::string>().empty());
  ASSERT_EQ(RunNavBinary("options", &out), 0);
  EXPECT_NE(out.find("continuous.stall_counts_track_steps"), std::string::npos) << out;
}

TEST(OptionsFrontEnds, DerivedChecksSetByNameAndJsonRoundTrip) {
  navigation::NavigatorOptions o;
  navigation::SetNavigatorOption(o, "continuous.tau", "2.5");
  navigation::SetNavigatorOption(o, "continuous.goal_lock", "false");
  navigation::SetNavigatorOption(o, "navigator.start_threshold", "0.7");
  EXPECT_EQ(o.continuous.tau, 2.5);
  EXPECT_FALSE(o.continuous.goal_lock);
  EXPECT_FLOAT_EQ(o.start_threshold.value_or(0), 0.7f);
  navigation::SetNavigatorOption(o, "navigator.start_threshold", "none");
  EXPECT_FALSE(o.start_threshold.has_value());
  EXPECT_THROW(navigation::SetNavigatorOption(o, "continuous.tau", "6x"), Error);
  try {
    navigation::SetNavigatorOption(o, "continuous.tauu", "1");
    ADD_FAILURE() << "unknown name accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("continuous.tau,"), std::string::npos) << e.what();  // lists the names
  }
  // Ranges: the declared ones, named.
  std::string error;
  o.continuous.tau = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "continuous.tau must be >= 0, got -1");
  o.continuous.tau = 2.5;
  o.discrete.kp = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "discrete.kp must be finite, got inf");
  o.discrete.kp = 1;
  navigation::NavigationMapOptions m;
  m.stuff_area_fraction = 0;
  EXPECT_FALSE(m.IsValid(&error));
  EXPECT_EQ(error, "stuff_area_fraction must be in (0, 1], got 0");
  // JSON both ways.
  o.continuous.stall_steps = 7;
  navigation::NavigatorOptions back;
  fields::FromJson(fields::ToJson(o), back);
  EXPECT_EQ(fields::ToJson(back), fields::ToJson(o));
  EXPECT_THROW(fields::FromJson(Json{{"continuous", {{"tauu", 1}}}}, back), Error);
  EXPECT_THROW(fields::FromJson(Json{{"continuous", {{"tau", "x"}}}}, back), Error);
  EXPECT_EQ(navigation::ParseControllerMode("discrete"), navigation::ControllerMode::kDiscrete);
  EXPECT_THROW(navigation::ParseControllerMode("teleport"), Error);
}

// eval navigation --shard K/N, then --combine (issue 27): the joined
// table and --json are the single run's, beside the wall times
// ("seconds", "seconds_per_step"; the combine's are the shards' sum).
TEST(NavigationCli, EvalNavigationShardsCombinedEqualOneRun) {
  const robohop::testing::TempDir tmp;
  const std::string grid = "eval navigation --seeds 3-4 --episodes 2 --setting random-walk --split easy,hard "
                           "--max-steps 30 --threads 1";
  const CliRun whole = RunRobohop(grid + " --json", tmp);
  ASSERT_EQ(whole.code, 0) << whole.err;
  const CliRun whole_text = RunRobohop(grid, tmp);
  ASSERT_EQ(whole_text.code, 0) << whole_text.err;
  const std::string dir = tmp.File("shards");
  for (int k = 0; k < 3; ++k) {  // 8 episodes: shards of 2, 3, 3; shard 1 spans both seeds
    // K from the array task's variable, as on Slurm.
    const CliRun r = RunRobohopWithEnv("SLURM_ARRAY_TASK_ID=" + std::to_string(k),
                                       grid + " --shard auto/3 --output-dir " + dir + " --json", tmp);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.Json()["shard"]["shard"], std::to_string(k) + "/3");
  }
  const CliRun joined = RunRobohop("eval navigation --combine " + dir + " --json", tmp);
  ASSERT_EQ(joined.code, 0) << joined.err;
  Json a = whole.Json(), b = joined.Json();
  ASSERT_EQ(b["episodes"].size(), 8u);
  for (Json* j : {&a, &b}) j->erase("seconds"), j->erase("seconds_per_step");
  EXPECT_EQ(a.dump(), b.dump());
  // The table, but for the last line's time.
  const CliRun joined_text = RunRobohop("eval navigation --combine " + dir, tmp);
  ASSERT_EQ(joined_text.code, 0) << joined_text.err;
  auto without_time = [](const std::string& s) { return s.substr(0, s.find(" episodes in ")); };
  EXPECT_EQ(without_time(joined_text.out), without_time(whole_text.out));

  // A grid option beside --combine: usage (2); a missing shard: bad input (1), named.
  EXPECT_EQ(RunRobohop("eval navigation --combine " + dir + " --seeds 3", tmp).code, 2);
  std::filesystem::remove(std::filesystem::path(dir) / "navigation-shard-00001-of-00003.json");
  const CliRun missing = RunRobohop("eval navigation --combine " + dir, tmp);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("navigation-shard-00001-of-00003.json"), std::string::npos) << missing.err;
  // --shard without --output-dir: usage.
  EXPECT_EQ(RunRobohop(grid + " --shard 0/3", tmp).code, 2);
}

}  // namespace
}  // namespace robohop::cli
