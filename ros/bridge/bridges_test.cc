// The ROS-free cores of the nodes, without ROS: map loading that keeps the
// previous map, goals refused naming them, the image-timeout stop on a
// fake clock, image conversion, controller options, and the simulator.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "bridge/navigator_bridge.h"
#include "bridge/sim_bridge.h"
#include "robohop/core/fields.h"
#include "robohop/core/map.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/models/runtime.h"
#include "robohop/models/test_models.h"
#include "robohop/navigation/navigator.h"
#include "robohop/report/report.h"
#include "robohop/sessions/merge.h"
#include "robohop/simulation/robot.h"
#include "robohop/storage/map_store.h"
#include "robohop/testing/testing.h"

namespace robohop::ros_bridge {
namespace {

// A small map of seed 1's first teach frames, and those frames.
struct SmallMap {
  testing::TempDir dir;
  std::string path;
  std::vector<cv::Mat> images;
  SmallMap() {
    SimBridge sim(SimBridgeOptions{});
    for (int i = 0; i < 6; ++i) {
      sim.Reset(sim.teach_poses()[i * 2]);
      images.push_back(sim.Render().clone());
    }
    path = dir.File("small.db");
    SaveNewMap(BuildMapFromImages(images, MapBuildOptions{}), path);
  }
};

const SmallMap& Map() {
  static const SmallMap m;
  return m;
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(NavigatorBridge, ARefusedMapKeepsThePreviousOne) {
  NavigatorBridge b(NavigatorBridgeOptions{});
  EXPECT_FALSE(b.has_map());
  const std::string bad = Map().dir.File("corrupt.db");
  std::ofstream(bad) << "SQLite format 3" << std::string(2000, 'x');
  EXPECT_NE(Message([&] { b.LoadMap(bad); }).find("corrupt.db"), std::string::npos);
  EXPECT_FALSE(b.has_map());
  b.LoadMap(Map().path);
  b.SetGoalNodes({3});
  EXPECT_NE(Message([&] { b.LoadMap(Map().dir.File("missing.db")); }).find("missing.db"), std::string::npos);
  EXPECT_TRUE(b.has_map());
  EXPECT_EQ(b.status().map, Map().path);
  EXPECT_EQ(b.status().goals, std::vector<std::uint32_t>{3});
}

// A merged map (issue 26): frames 0-3 and 2-5 of the small map's images
// mapped apart and merged (sessions 0 and 1). The bridge loads it, says its
// sessions, plans from an image only session 0 saw to a goal only session
// 1 saw, and each status names the session of the frame it localized in.
TEST(NavigatorBridge, DrivesAMergedMapAndSaysTheSessionItLocalizedIn) {
  const std::vector<cv::Mat>& images = Map().images;
  std::vector<sessions::MergeInput> inputs;
  inputs.push_back({BuildMapFromImages({images.begin(), images.begin() + 4}, MapBuildOptions{}), "a.db"});
  inputs.push_back({BuildMapFromImages({images.begin() + 2, images.end()}, MapBuildOptions{}), "b.db"});
  const sessions::MergeResult merged = sessions::MergeMaps(std::move(inputs), sessions::MergeOptions{});
  const TopologicalMap& map = merged.map;
  ASSERT_EQ(map.NumSessions(), 2u);
  ASSERT_GT(map.CountEdges(EdgeType::kCrossSession), 0u) << "the two sessions are not linked (test premise)";
  const std::string path = Map().dir.File("merged.db");
  SaveNewMap(map, path);
  NavigatorBridge b(NavigatorBridgeOptions{});
  const std::string summary = b.LoadMap(path);
  const auto name = [&](std::uint32_t s) { return map.sessions[s].name.empty() ? map.sessions[s].id : map.sessions[s].name; };
  EXPECT_NE(summary.find(fmt::format("2 sessions ({}, {}), {} cross-session edges", name(0), name(1),
                                     map.CountEdges(EdgeType::kCrossSession))),
            std::string::npos)
      << summary;
  // The goal: an object of session 1's last frame (image 5, which session 0 never saw).
  const FrameId last(static_cast<std::uint32_t>(map.NumFrames() - 1));
  ASSERT_EQ(map.frames[last.value].session, 1u);
  const auto [first, end] = map.FrameNodes(last);
  std::optional<std::uint32_t> goal;
  for (std::uint32_t n = first.value; n < end.value && !goal; ++n)
    if (map.segments[n].area < 0.05 * map.frames[last.value].width * map.frames[last.value].height) goal = n;
  ASSERT_TRUE(goal.has_value());
  b.SetGoalNodes({*goal});
  std::vector<NavigatorStatus> statuses;
  for (std::size_t i = 0; i < images.size(); ++i) {
    statuses.push_back(b.OnImage(images[i], static_cast<double>(i)).status);
    const NavigatorStatus& st = statuses.back();
    if (st.localized_frame >= 0) {
      const std::uint32_t s = map.frames[st.localized_frame].session;
      EXPECT_EQ(st.localized_session, static_cast<int>(s)) << "image " << i;
      EXPECT_EQ(st.localized_session_id, map.sessions[s].id) << "image " << i;
      EXPECT_EQ(st.localized_session_name, map.sessions[s].name) << "image " << i;
    } else {
      EXPECT_EQ(st.localized_session, -1) << "image " << i;
    }
    if (st.final) break;
  }
  // Image 0, which only session 0 saw: localized, with a path to the goal
  // (from session 0's nodes only over the cross-session edges).
  EXPECT_GE(statuses[0].localized_frame, 0) << statuses[0].state << " " << statuses[0].reason;
  EXPECT_GE(statuses[0].path_length, 0) << statuses[0].reason;
  EXPECT_TRUE(std::any_of(statuses.begin(), statuses.end(),
                          [](const NavigatorStatus& st) { return st.localized_session == 1; }))
      << "never localized in session 1";
}

TEST(NavigatorBridge, GoalsThatDoNotExistAreRefusedNamingThem) {
  NavigatorBridge b(NavigatorBridgeOptions{});
  EXPECT_NE(Message([&] { b.SetGoalNodes({1}); }).find("no map"), std::string::npos);
  b.LoadMap(Map().path);
  b.SetGoalNodes({2});
  EXPECT_NE(Message([&] { b.SetGoalNodes({1, 987654}); }).find("987654"), std::string::npos);
  EXPECT_NE(Message([&] { b.SetGoalFrameSegment(4242, 0); }).find("4242"), std::string::npos);
  EXPECT_EQ(b.status().goals, std::vector<std::uint32_t>{2});  // unchanged
  EXPECT_EQ(b.SetGoalFrameSegment(1, 0).size(), 1u);
}

// Issue 24.2: a goal so large it is stuff is cut out of the planning graph;
// set_goal refuses it, naming node, area, rule and the node's parameter,
// and keeps the goal; with ~stuff_area_fraction raised it is accepted.
TEST(NavigatorBridge, AStuffGoalIsRefusedNamingTheRuleAndTheParameter) {
  const TopologicalMap map = LoadMap(Map().path);
  std::optional<std::uint32_t> stuff;
  for (std::uint32_t n = 0; n < map.NumNodes() && !stuff; ++n) {
    const Frame& f = map.frames[map.nodes[n].frame.value];
    if (map.segments[n].area > 0.1 * f.width * f.height) stuff = n;
  }
  ASSERT_TRUE(stuff) << "no node covers more than 10% of its frame (test premise)";
  NavigatorBridge b(NavigatorBridgeOptions{});
  b.LoadMap(Map().path);
  b.SetGoalFrameSegment(1, 0);
  const std::vector<std::uint32_t> before = b.status().goals;
  const Node& node = map.nodes[*stuff];
  const std::string m = Message([&] { b.SetGoalFrameSegment(node.frame.value, node.segment_index); });
  for (const std::string part : {"goal node " + std::to_string(*stuff) + " (frame " + std::to_string(node.frame.value) +
                                     ", segment " + std::to_string(node.segment_index) + ")",
                                 std::string("more than stuff_area_fraction 0.1"), std::string("~stuff_area_fraction")})
    EXPECT_NE(m.find(part), std::string::npos) << part << " in: " << m;
  EXPECT_EQ(b.status().goals, before);
  NavigatorBridgeOptions loose;
  loose.navigation_map["stuff_area_fraction"] = 1;
  loose.navigation_map["stuff_width_fraction"] = 1;
  NavigatorBridge l(loose);
  l.LoadMap(Map().path);
  EXPECT_EQ(l.SetGoalNodes({*stuff}), std::vector<std::uint32_t>{*stuff});
  loose.navigation_map["stuff_area_fraction"] = 0;
  EXPECT_NE(Message([&] { NavigatorBridge{loose}; }).find("stuff_area_fraction"), std::string::npos);
}

// The status is the report module's typed step (report.h), in both modes:
// a Navigator of the same map and options, fed the same images, reports the
// same state, reason, localized frame (in discrete mode the tracked plan
// node's frame), matches, path length, step and finality.
TEST(NavigatorBridge, TheStatusIsTheReportsStep) {
  const auto map = std::make_shared<const TopologicalMap>(LoadMap(Map().path));
  for (const char* mode : {"continuous", "discrete"}) {
    SCOPED_TRACE(mode);
    NavigatorBridgeOptions o;
    o.mode = mode;
    NavigatorBridge b(o);
    b.LoadMap(Map().path);
    b.SetGoalFrameSegment(5, 0);
    navigation::NavigatorOptions no;
    no.mode = fields::ParseEnum<navigation::ControllerMode>(mode, "mode");
    navigation::Navigator n(navigation::NavigationMap::Create(map, navigation::NavigationMapOptions{}), no);
    n.SetGoal({navigation::NodeOfFrameSegment(*map, 5, 0)});
    bool localized = false;
    for (std::size_t i = 0; i < Map().images.size(); ++i) {
      const NavigatorStatus st = b.OnImage(Map().images[i], static_cast<double>(i)).status;
      const report::NavigationStepReport r = report::ReportNavigationStep(n.Step(Map().images[i]), map.get());
      EXPECT_EQ(st.state, r.state);
      EXPECT_EQ(st.reason, r.reason);
      EXPECT_EQ(st.localized_frame, r.localized_frame ? static_cast<int>(*r.localized_frame) : -1);
      EXPECT_EQ(st.matches, static_cast<int>(r.matches));
      EXPECT_EQ(st.path_length, r.path_length);
      EXPECT_EQ(st.step, r.step);
      EXPECT_EQ(st.final, r.final);
      localized = localized || st.localized_frame >= 0;
      if (r.final) break;
    }
    EXPECT_TRUE(localized) << "never localized: the comparison says little";
  }
}

TEST(NavigatorBridge, NoImageWithinTheTimeoutGivesAZeroCommand) {
  NavigatorBridgeOptions o;
  o.image_timeout_s = 0.5;
  NavigatorBridge b(o);
  b.LoadMap(Map().path);
  EXPECT_FALSE(b.CheckImageTimeout(5.0));  // no goal: nothing to stop
  b.SetGoalFrameSegment(5, 0);
  EXPECT_FALSE(b.CheckImageTimeout(10.0));  // the goal starts the clock
  EXPECT_FALSE(b.CheckImageTimeout(10.4));
  const auto zero = b.CheckImageTimeout(10.6);
  ASSERT_TRUE(zero);
  EXPECT_EQ(zero->v, 0);
  EXPECT_EQ(zero->omega, 0);
  EXPECT_EQ(zero->status.state, "timeout");
  const BridgeCommand c = b.OnImage(Map().images[0], 11.0);
  EXPECT_NE(c.status.state, "timeout");
  EXPECT_GT(c.status.step_time_s, 0);
  EXPECT_FALSE(b.CheckImageTimeout(11.3));
  EXPECT_TRUE(b.CheckImageTimeout(11.6));
  b.Stop();
  EXPECT_FALSE(b.CheckImageTimeout(20.0));  // stopped: zero already, nothing to time out
  EXPECT_FALSE(b.Annotated().empty());
}

TEST(NavigatorBridge, ControllerOptionsByNameWithTheControllersRanges) {
  const std::vector<std::string> names = ControllerOptionNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "continuous.forward_speed"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "discrete.kp"), names.end());
  NavigatorBridgeOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.controller["continuous.forward_speed"] = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("forward_speed"), std::string::npos) << error;
  o.controller = {{"continuous.speeed", 1}};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("speeed"), std::string::npos) << error;
  o.controller = {{"discrete.done_frames", 2.5}};
  EXPECT_FALSE(o.IsValid(&error));
  o = NavigatorBridgeOptions{};
  o.mode = "teleport";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THROW(NavigatorBridge{o}, std::exception);
  // ~device: a name of robohop::Device, the others refused with the choices.
  o = NavigatorBridgeOptions{};
  for (const auto& n : kDeviceNames) {
    o.device = n.name;
    EXPECT_TRUE(o.IsValid(&error)) << n.name << ": " << error;
  }
  o.device = "gpu";
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "device: cpu or cuda, got 'gpu'");
}

// Issue 25 acceptance (ROS side): every declared field of the controller
// and navigation-map options is a parameter of the node under its name
// (~continuous/tau, ~layers; the node reads exactly these lists) and the
// bridge accepts it.
TEST(NavigatorBridge, EveryDeclaredOptionIsANodeParameter) {
  const std::vector<std::string> controller = ControllerOptionNames(), map = NavigationMapOptionNames();
  auto has = [](const std::vector<std::string>& v, const std::string& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  };
  for (const std::string& name : fields::Names<navigation::NavigatorOptions>()) {
    EXPECT_TRUE(has(controller, name)) << "no ROS parameter for " << name;
    NavigatorBridgeOptions o;
    o.controller[name] = 1;  // in every field's range, a flag and an integer
    std::string error;
    EXPECT_TRUE(o.IsValid(&error)) << name << ": " << error;
  }
  for (const std::string& name : fields::Names<navigation::NavigationMapOptions>()) {
    EXPECT_TRUE(has(map, name)) << "no ROS parameter for " << name;
    EXPECT_EQ(ParameterName(name), name);
    NavigatorBridgeOptions o;
    o.navigation_map[name] = 1;
    std::string error;
    EXPECT_TRUE(o.IsValid(&error)) << name << ": " << error;
  }
  EXPECT_EQ(ParameterName("continuous.tau"), "continuous/tau");
  NavigatorBridgeOptions bad;
  bad.navigation_map["layerz"] = 1;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("layerz"), std::string::npos) << error;
  bad = NavigatorBridgeOptions{};
  bad.navigation_map["layers"] = 9;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("layers must be in [0, 8]"), std::string::npos) << error;
}

TEST(NavigatorBridge, ATextGoalIsTheBestClipMatch) {
  ROBOHOP_REQUIRE_TEST_MODELS(dir);
  const cv::Rect red(4, 20, 24, 24), green(40, 76, 24, 24), yellow(72, 20, 24, 24), blue(132, 20, 24, 24);
  std::vector<cv::Mat> images;
  for (int f = 0; f < 3; ++f) {
    cv::Mat image(120, 160, CV_8UC3, cv::Scalar(255, 255, 255));
    image(red).setTo(cv::Scalar(0, 0, 255));
    image(green).setTo(cv::Scalar(0, 255, 0));
    image(yellow).setTo(cv::Scalar(0, 255, 255));
    image(blue).setTo(cv::Scalar(255, 0, 0));
    images.push_back(image);
  }
  MapBuildOptions build;
  build.processing_width = 160;
  build.clip.model_dir = dir + "/clip_tiny";
  testing::TempDir tmp;
  const std::string path = tmp.File("clip.db");
  const TopologicalMap map = BuildMapFromImages(images, build);
  SaveNewMap(map, path);
  NavigatorBridge b(NavigatorBridgeOptions{});
  b.LoadMap(path);
  const std::vector<std::uint32_t> goal = b.SetGoalText("yellow");
  ASSERT_EQ(goal.size(), 1u);
  const Segment& s = map.segments[goal[0]];
  EXPECT_TRUE(yellow.contains(cv::Point(int(s.centroid_x), int(s.centroid_y))))
      << "goal node " << goal[0] << " at " << s.centroid_x << ", " << s.centroid_y;
  // A map without CLIP vectors refuses text goals, naming the map.
  b.LoadMap(Map().path);
  EXPECT_NE(Message([&] { b.SetGoalText("yellow"); }).find("small.db"), std::string::npos);
}

TEST(ImageFromRaw, ConvertsEncodingsAndRefusesShortOrUnknownData) {
  const std::vector<std::uint8_t> rgb = {10, 20, 30, 40, 50, 60, 0, 0};  // 2 x 1 rgb8, step 8
  const cv::Mat bgr = ImageFromRaw("rgb8", 2, 1, 8, rgb.data(), rgb.size(), "/camera");
  ASSERT_EQ(bgr.size(), cv::Size(2, 1));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(60, 50, 40));
  const std::vector<std::uint8_t> mono16 = {0x00, 0x80, 0xff, 0xff};  // little-endian 0x8000, 0xffff
  const cv::Mat grey = ImageFromRaw("mono16", 2, 1, 4, mono16.data(), mono16.size(), "/camera");
  EXPECT_EQ(grey.at<cv::Vec3b>(0, 0)[0], 128);
  EXPECT_EQ(grey.at<cv::Vec3b>(0, 1)[0], 255);
  EXPECT_NE(Message([&] { ImageFromRaw("yuv422", 2, 1, 4, rgb.data(), rgb.size(), "/camera"); }).find("yuv422"),
            std::string::npos);
  EXPECT_NE(Message([&] { ImageFromRaw("bgr8", 2, 2, 6, rgb.data(), rgb.size(), "/camera"); }).find("/camera"),
            std::string::npos);
  EXPECT_NE(Message([&] { ImageFromRaw("bgr8", 2, 1, 3, rgb.data(), rgb.size(), "/camera"); }).find("step"),
            std::string::npos);
}

// The sim node's parameters are the simulator's declared options
// (simulation::SimWorldOptions), today's ~seed, ~dt, ~width, ~height,
// ~hfov_deg and ~bumper_recovery among them; ranges are its IsValid.
TEST(SimBridge, EveryDeclaredOptionIsANodeParameter) {
  const std::vector<std::string> names = SimOptionNames();
  EXPECT_EQ(names, fields::Names<simulation::SimWorldOptions>());
  for (const char* today : {"seed", "dt", "width", "height", "hfov_deg", "bumper_recovery"})
    EXPECT_NE(std::find(names.begin(), names.end(), today), names.end()) << "no parameter ~" << today;
  simulation::SimWorldOptions defaults;
  fields::ForEachField(defaults, [&](const std::string& name, auto& member, const fields::Spec&) {
    SimBridgeOptions o;
    o.options[name] = static_cast<double>(member);  // the default, by name
    std::string error;
    EXPECT_TRUE(o.IsValid(&error)) << name << ": " << error;
  });
  SimBridgeOptions o;
  o.options = {{"seed", 3}, {"width", 64}, {"height", 48}, {"hfov_deg", 90}, {"dt", 0.1}, {"bumper_recovery", 0}};
  SimBridge sim(o);
  EXPECT_EQ(sim.Render().size(), cv::Size(64, 48));
  const SimPose start = sim.pose();
  sim.Step(0.5, 0);
  EXPECT_LE(std::hypot(sim.pose().x - start.x, sim.pose().y - start.y), 0.05 + 1e-9);  // 0.5 m/s x 0.1 s
  SimBridgeOptions bad;
  bad.options["hfov"] = 90;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("unknown simulator option 'hfov' (the names: seed, rooms"), std::string::npos) << error;
  bad.options = {{"hfov_deg", 170}};
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("camera hfov_deg must be in (1, 170)"), std::string::npos) << error;
  bad.options = {{"seed", -1}};
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("seed"), std::string::npos) << error;
}

TEST(SimBridge, StepsTheUnicycleResetsAndMeasuresTheGoalDistance) {
  SimBridge sim(SimBridgeOptions{});
  const SimPose start = sim.pose();
  EXPECT_EQ(sim.Render().size(), cv::Size(320, 240));
  sim.Step(0.5, 0);
  const SimPose p = sim.pose();
  EXPECT_NEAR(std::hypot(p.x - start.x, p.y - start.y), 0.1, 0.02);  // 0.5 m/s x 0.2 s, unless blocked
  EXPECT_EQ(sim.steps(), 1u);
  EXPECT_LT(sim.GoalDistance(), 0);
  EXPECT_NE(Message([&] { sim.SetGoalInstance(99999); }).find("99999"), std::string::npos);
  EXPECT_NE(Message([&] { sim.Reset({-1000, -1000, 0}); }).find("not free"), std::string::npos);
  // A non-finite cmd_vel is refused, naming the topic, and the robot does not move.
  EXPECT_EQ(Message([&] { sim.Step(std::nan(""), 0); }).rfind("cmd_vel: ", 0), 0u);
  EXPECT_EQ(sim.pose().x, p.x);
  EXPECT_EQ(sim.steps(), 1u);
  sim.Reset(start);
  EXPECT_EQ(sim.steps(), 0u);
  EXPECT_EQ(sim.pose().x, start.x);
}

}  // namespace
}  // namespace robohop::ros_bridge
