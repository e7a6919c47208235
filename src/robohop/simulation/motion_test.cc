// The unicycle robot's collisions and the geodesic distance fields.
#include <cmath>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/sim_test_scenes.h"

namespace robohop::simulation {
namespace {

constexpr double kPi = 3.14159265358979323846;
using testing::Box;
using testing::OneRoom;

RobotOptions Robot(double dt, double max_v) {
  RobotOptions r;
  r.dt = dt;
  r.max_v = max_v;
  return r;
}

TEST(Unicycle, FreeMotionFollowsTheExactArcAndClamps) {
  const World world = OneRoom(0, 0, 10, 4, {});
  RobotOptions robot = Robot(1.0, 0.5);
  const StepResult arc = StepUnicycle(world, {5, 1, 0}, 0.5, 0.5, robot);
  EXPECT_FALSE(arc.collided);
  EXPECT_NEAR(arc.pose.x, 5 + std::sin(0.5), 1e-9);  // radius v / omega = 1
  EXPECT_NEAR(arc.pose.y, 1 + (1 - std::cos(0.5)), 1e-9);
  EXPECT_NEAR(arc.pose.yaw, 0.5, 1e-12);
  const StepResult fast = StepUnicycle(world, {5, 2, 0}, 10, 100, robot);  // clamped
  EXPECT_NEAR(std::hypot(fast.pose.x - 5, fast.pose.y - 2), 2 * (0.5 / 1.5) * std::sin(0.75), 1e-9);  // chord of the clamped arc
  EXPECT_NEAR(fast.pose.yaw, 1.5, 1e-12);
}

TEST(Unicycle, StopsAtAWallAndStillTurns) {
  const World world = OneRoom(0, 0, 10, 4, {});
  const RobotOptions robot = Robot(10.0, 0.5);  // would drive 5 m
  const StepResult r = StepUnicycle(world, {1, 2, kPi}, 0.5, 0.0, robot);
  EXPECT_TRUE(r.collided);
  EXPECT_NEAR(r.pose.x, 0.2, 0.01);  // disc radius 0.2 touches x = 0
  EXPECT_TRUE(world.IsFree(r.pose.x, r.pose.y, robot.radius));
  RobotOptions turning = Robot(1.0, 0.5);
  const StepResult t = StepUnicycle(world, {0.2005, 2, kPi}, 0.5, 1.0, turning);
  EXPECT_TRUE(t.collided);
  EXPECT_NEAR(std::remainder(t.pose.yaw - (kPi + 1.0), 2 * kPi), 0, 1e-9);
}

TEST(Unicycle, StopsAtAnObjectWithoutTunnellingAtHighSpeed) {
  // A thin blocking panel (2 cm) across the room at x = 5.
  const World world = OneRoom(0, 0, 10, 4, {Box("shelf", 5, 2, 0.01, 2, 0, 2)});
  const RobotOptions robot = Robot(1.0, 100.0);
  const StepResult r = StepUnicycle(world, {3, 2, 0}, 100.0, 0.0, robot);
  EXPECT_TRUE(r.collided);
  EXPECT_LT(r.pose.x, 5 - 0.01 - 0.2 + 1e-6);
  EXPECT_GT(r.pose.x, 5 - 0.01 - 0.2 - 0.03);
  // A painting does not block.
  const World art = OneRoom(0, 0, 10, 4, {[] {
    SimObject p = Box("painting", 5, 2, 0.01, 2, 1, 1.7);
    p.blocks_motion = false;
    return p;
  }()});
  EXPECT_FALSE(StepUnicycle(art, {3, 2, 0}, 4.0, 0.0, Robot(1.0, 4.0)).collided);
  EXPECT_THROW(StepUnicycle(world, {3, 2, 0}, std::nan(""), 0.0, robot), Error);
}

// An L-shaped corridor: 8.8 x 1.2 along x, then 1.2 x 10 up along y.
World LCorridor() {
  World::Layout layout;
  layout.rooms = {cv::Rect2d(0, 0, 8.8, 1.2), cv::Rect2d(8.8, 0, 1.2, 10)};
  return World::FromLayout(layout);
}

// Length of the 8-connected (octile) grid metric between two points.
double Octile(cv::Point2d a, cv::Point2d b) {
  const double dx = std::abs(a.x - b.x), dy = std::abs(a.y - b.y);
  return std::max(dx, dy) - std::min(dx, dy) + std::sqrt(2.0) * std::min(dx, dy);
}

TEST(Geodesic, LShapedCorridorMatchesTheAnalyticLength) {
  const World world = LCorridor();
  const double r = 0.2;
  const cv::Point2d start(0.5, 0.6), goal(9.4, 9.5);
  const GeodesicField field = GeodesicField::ToPoint(world, goal, r);
  // The shortest path wraps the inner corner (8.8, 1.2) at distance r.
  const cv::Point2d corner(8.8 + r / std::sqrt(2.0), 1.2 - r / std::sqrt(2.0));
  const double expected = Octile(start, corner) + Octile(corner, goal);
  const double cell = world.options().cell_size;
  EXPECT_NEAR(field.At(start), expected, 4 * cell);
  EXPECT_GT(field.At(start), cv::norm(goal - start));  // longer than the straight line
  EXPECT_NEAR(field.At(goal), 0, 1e-12);

  const std::vector<cv::Point2d> path = field.PathFrom(start);
  ASSERT_GE(path.size(), 2u);
  EXPECT_LT(cv::norm(path.back() - goal), cell);
  EXPECT_EQ(path.front(), start);  // then cell centres, one grid step apart
  EXPECT_LE(cv::norm(path[1] - path[0]), 1.5 * std::sqrt(2.0) * cell);
  for (std::size_t k = 1; k < path.size(); ++k) {
    if (k >= 2) EXPECT_LE(cv::norm(path[k] - path[k - 1]), std::sqrt(2.0) * cell + 1e-9);
    EXPECT_TRUE(world.IsFree(path[k].x, path[k].y, r)) << k;
  }
}

TEST(Geodesic, UnreachableIsInfinity) {
  World::Layout layout;  // two rooms without a door
  layout.rooms = {cv::Rect2d(0, 0, 4, 4), cv::Rect2d(4.2, 0, 4, 4)};
  const World world = World::FromLayout(layout);
  const GeodesicField field = GeodesicField::ToPoint(world, {2, 2}, 0.2);
  EXPECT_NEAR(field.At({3, 2}), 1.0, 0.06);
  EXPECT_EQ(field.At({6, 2}), GeodesicField::kUnreachable);     // other room
  EXPECT_EQ(field.At({4.1, 2}), GeodesicField::kUnreachable);   // in the wall
  EXPECT_EQ(field.At({-50, 2}), GeodesicField::kUnreachable);   // outside
  EXPECT_TRUE(field.PathFrom({6, 2}).empty());
}

TEST(Geodesic, DistanceToAnObjectIsZeroBesideIt) {
  const World world = OneRoom(0, 0, 10, 4, {Box("sofa", 8, 2, 0.5, 0.5, 0, 0.8)});
  const int id = world.objects()[0].instance_id;
  const GeodesicField field = GeodesicField::ToObject(world, id, 0.2);
  EXPECT_EQ(field.At({7.26, 2}), 0);                   // 0.24 m from the face
  EXPECT_NEAR(field.At({5.0, 2}), 7.5 - 5.0 - 0.25, 0.1);  // straight approach
  EXPECT_EQ(field.At({8, 2}), GeodesicField::kUnreachable);  // inside it
  EXPECT_THROW(GeodesicField::ToObject(world, 1, 0.2), Error);  // the floor
}

}  // namespace
}  // namespace robohop::simulation
