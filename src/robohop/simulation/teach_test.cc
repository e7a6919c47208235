// Teach runs: free, evenly spaced poses with smooth turns; the written data
// set folder in the format `robohop eval association` reads.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/testing/testing.h"

namespace robohop::simulation {
namespace {

World SeedWorld(std::uint32_t seed) {
  WorldOptions options;
  options.seed = seed;
  return World::Generate(options);
}

TEST(Teach, PosesAreFreeEvenlySpacedAndTurnSmoothly) {
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const World world = SeedWorld(seed);
    TeachOptions options;
    const TeachRun run = PlanTeachRun(world, options);
    ASSERT_EQ(run.poses.size(), run.path_m.size());
    EXPECT_GE(run.poses.size(), 40u) << "seed " << seed;
    EXPECT_LE(run.poses.size(), 400u) << "seed " << seed;
    EXPECT_EQ(run.waypoints.size(), 4u);
    for (std::size_t k = 0; k < run.poses.size(); ++k) {
      const Pose2D& p = run.poses[k];
      EXPECT_TRUE(world.IsFree(p.x, p.y, options.robot_radius)) << "seed " << seed << " pose " << k;
      if (k == 0) continue;
      const Pose2D& q = run.poses[k - 1];
      EXPECT_LE(std::hypot(p.x - q.x, p.y - q.y), options.step_m + 1e-6);
      EXPECT_LE(std::abs(std::remainder(p.yaw - q.yaw, 2 * 3.14159265358979323846)), 0.3 + 1e-9);
      EXPECT_GE(run.path_m[k], run.path_m[k - 1]);
    }
    // Waypoints lie in different rooms, one after the other.
    for (std::size_t w = 1; w < run.waypoints.size(); ++w)
      EXPECT_NE(world.RoomOf(run.waypoints[w]), world.RoomOf(run.waypoints[w - 1]));
  }
}

TEST(Teach, SameWorldSameRun) {
  const TeachRun a = PlanTeachRun(SeedWorld(5), TeachOptions{});
  const TeachRun b = PlanTeachRun(SeedWorld(5), TeachOptions{});
  ASSERT_EQ(a.poses.size(), b.poses.size());
  for (std::size_t k = 0; k < a.poses.size(); ++k) {
    EXPECT_EQ(a.poses[k].x, b.poses[k].x);
    EXPECT_EQ(a.poses[k].yaw, b.poses[k].yaw);
  }
  TeachOptions bad;
  bad.step_m = 0;
  EXPECT_THROW(PlanTeachRun(SeedWorld(5), bad), Error);
}

TEST(Teach, CameraRarelyFacesANearWall) {
  const World world = SeedWorld(2);
  const TeachRun run = PlanTeachRun(world, TeachOptions{});
  CameraOptions camera;
  camera.width = 64;
  camera.height = 48;
  Renderer renderer(world, camera);
  int close = 0;
  for (const Pose2D& p : run.poses) close += renderer.Render(p).depth.at<float>(24, 32) < 0.5f;
  EXPECT_LE(close, static_cast<int>(run.poses.size()) / 20);
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in);
}

TEST(Teach, WritesTheAssociationDatasetFormat) {
  const World world = SeedWorld(1);
  TeachRun run = PlanTeachRun(world, TeachOptions{});
  run.poses.resize(6);
  run.path_m.resize(6);
  CameraOptions camera;
  camera.width = 80;
  camera.height = 60;
  robohop::testing::TempDir dir;
  std::size_t reported = 0;
  WriteTeachRun(world, run, camera, dir.path().string(), [&](std::size_t done, std::size_t total) {
    reported = done;
    EXPECT_EQ(total, 6u);
    return true;
  });
  EXPECT_EQ(reported, 6u);
  const nlohmann::json categories = ReadJson(dir.File("categories.json"));
  Renderer renderer(world, camera);
  for (int k = 0; k < 6; ++k) {
    const std::string name = "0000" + std::to_string(k) + ".png";
    const cv::Mat image = cv::imread(dir.File("images/" + name), cv::IMREAD_UNCHANGED);
    const cv::Mat ids = cv::imread(dir.File("instances/" + name), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(image.empty());
    ASSERT_FALSE(ids.empty());
    EXPECT_EQ(image.type(), CV_8UC3);
    EXPECT_EQ(ids.type(), CV_16UC1);
    EXPECT_EQ(ids.size(), image.size());
    cv::Mat expected;
    renderer.Render(run.poses[static_cast<std::size_t>(k)]).instance_ids.convertTo(expected, CV_16U);
    EXPECT_EQ(cv::countNonZero(ids != expected), 0);
    for (int r = 0; r < ids.rows; ++r)
      for (int c = 0; c < ids.cols; ++c) {
        const int id = ids.at<std::uint16_t>(r, c);
        ASSERT_GT(id, 0);
        ASSERT_TRUE(categories.contains(std::to_string(id))) << id;
        EXPECT_EQ(categories[std::to_string(id)], world.CategoryOf(id));
      }
  }
  const nlohmann::json poses = ReadJson(dir.File("poses.json"));
  ASSERT_EQ(poses["poses"].size(), 6u);
  EXPECT_DOUBLE_EQ(poses["poses"][3]["x"].get<double>(), run.poses[3].x);
  EXPECT_EQ(poses["world"]["seed"].get<std::uint32_t>(), 1u);
  EXPECT_EQ(poses["camera"]["width"].get<int>(), 80);
  // A cancelled run and an unwritable folder are errors, not crashes.
  EXPECT_THROW(WriteTeachRun(world, run, camera, dir.File("again"),
                             [](std::size_t, std::size_t) { return false; }),
               Error);
  std::ofstream(dir.File("file")) << "x";
  try {
    WriteTeachRun(world, run, camera, dir.File("file"));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.File("file")), std::string::npos) << e.what();
  }
}

TEST(Teach, TopDownDrawsTheWorldAndPath) {
  const World world = SeedWorld(1);
  const TeachRun run = PlanTeachRun(world, TeachOptions{});
  const cv::Mat plain = DrawTopDown(world, {}, 20);
  const cv::Mat with_path = DrawTopDown(world, {run.poses}, 20);
  EXPECT_EQ(plain.cols, static_cast<int>(std::ceil(world.Extent().width * 20)));
  EXPECT_GT(cv::norm(plain, with_path, cv::NORM_L1), 0);
  EXPECT_THROW(DrawTopDown(world, {}, 0), Error);
  // A goal ring changes only pixels near that object (red there).
  const SimObject& goal = world.objects().front();
  const cv::Mat ringed = DrawTopDown(world, {}, 20, goal.instance_id);
  cv::Mat diff;
  cv::absdiff(plain, ringed, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point> changed;
  cv::findNonZero(diff, changed);
  ASSERT_FALSE(changed.empty());
  const double reach = (std::hypot(goal.half_extent.x, goal.half_extent.y) + 0.4) * 20;
  const cv::Point2d centre((goal.center.x - world.Origin().x) * 20,
                           plain.rows - 1 - (goal.center.y - world.Origin().y) * 20);
  for (const cv::Point& p : changed) EXPECT_LE(cv::norm(cv::Point2d(p) - centre), reach);
}

}  // namespace
}  // namespace robohop::simulation
