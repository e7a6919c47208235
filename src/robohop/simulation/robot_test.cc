// The simulated robot (robot.h): the unicycle through the bumper reflex,
// the camera at its pose, Reset's checks.
#include "robohop/simulation/robot.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "robohop/core/error.h"
#include "robohop/simulation/sim_test_scenes.h"

namespace robohop::simulation {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Facing the wall at x = 0 from 0.6 m: a step of 0.5 m/s for 1 s bumps it.
SimRobotOptions OneSecondSteps(bool bumper_recovery) {
  SimRobotOptions o;
  o.camera.width = 32, o.camera.height = 24;
  o.robot.dt = 1.0;
  o.bumper_recovery = bumper_recovery;
  return o;
}

// The robot is the reflex and the unicycle, step for step: against a hand
// loop of BumperReflex + StepUnicycle (what eval navigation and the ROS
// node each did), the same poses, collisions and applied commands.
TEST(SimRobot, StepsAreTheBumperReflexThenTheUnicycle) {
  const World world = testing::OneRoom(0, 0, 10, 4, {});
  const SimRobotOptions o = OneSecondSteps(true);
  SimRobot robot(world, o, {0.6, 2, kPi});
  BumperReflex reflex;
  Pose2D pose{0.6, 2, kPi};
  bool collided = false, bumped = false, recovered = false;
  for (int step = 0; step < 12; ++step) {
    double v = 0.5, omega = -0.2;
    const SimRobot::Motion& m = robot.Step(v, omega);
    reflex.Apply(collided, o.robot.max_omega, &v, &omega);
    const StepResult r = StepUnicycle(world, pose, v, omega, o.robot);
    EXPECT_EQ(m.pose.x, r.pose.x) << step;
    EXPECT_EQ(m.pose.y, r.pose.y) << step;
    EXPECT_EQ(m.pose.yaw, r.pose.yaw) << step;
    EXPECT_EQ(m.collided, r.collided) << step;
    EXPECT_EQ(m.v, v) << step;
    EXPECT_EQ(m.omega, omega) << step;
    bumped |= r.collided;
    recovered |= v == 0 && omega == -o.robot.max_omega;  // the reflex turned it
    pose = r.pose, collided = r.collided;
  }
  EXPECT_TRUE(bumped);
  EXPECT_TRUE(recovered);
  EXPECT_EQ(robot.steps(), 12u);
}

TEST(SimRobot, WithoutTheReflexItIsTheBareUnicycleAndClampsWhatItReports) {
  const World world = testing::OneRoom(0, 0, 10, 4, {});
  const SimRobotOptions o = OneSecondSteps(false);
  SimRobot robot(world, o, {0.6, 2, kPi});
  Pose2D pose{0.6, 2, kPi};
  for (int step = 0; step < 4; ++step) {
    const SimRobot::Motion& m = robot.Step(2.0, 0.1);
    const StepResult r = StepUnicycle(world, pose, 2.0, 0.1, o.robot);
    EXPECT_EQ(m.pose.x, r.pose.x) << step;
    EXPECT_EQ(m.pose.yaw, r.pose.yaw) << step;
    EXPECT_EQ(m.collided, r.collided) << step;
    EXPECT_EQ(m.v, o.robot.max_v) << step;  // clamped
    EXPECT_EQ(m.omega, 0.1) << step;        // no reflex after the bump
    pose = r.pose;
  }
  EXPECT_TRUE(robot.collided());
}

TEST(SimRobot, RendersWhatTheCameraSeesAtItsPose) {
  const World world = testing::OneRoom(0, 0, 10, 4, {testing::Box("chair", 5, 2, 0.3, 0.3, 0, 0.8)});
  const SimRobotOptions o = OneSecondSteps(true);
  SimRobot robot(world, o, {2, 2, 0});
  robot.Step(0.5, 0.3);
  Renderer renderer(world, o.camera);
  const RenderedFrame& want = renderer.Render(robot.pose());
  const RenderedFrame& got = robot.Render();
  ASSERT_EQ(got.bgr.size(), cv::Size(32, 24));
  EXPECT_EQ(cv::norm(got.bgr, want.bgr, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(got.instance_ids, want.instance_ids, cv::NORM_INF), 0);
}

TEST(SimRobot, ResetChecksThePoseAndForgetsTheRecovery) {
  const World world = testing::OneRoom(0, 0, 10, 4, {});
  SimRobot robot(world, OneSecondSteps(true), {0.6, 2, kPi});
  robot.Step(0.5, 0);
  ASSERT_TRUE(robot.collided());
  try {
    robot.Reset({0.1, 2, 0});  // the disc (0.2 m) overlaps the wall at x = 0
    FAIL() << "a pose in the wall was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pose (0.10, 2.00) is not free space for a robot of radius 0.2 m"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(robot.Reset({std::numeric_limits<double>::quiet_NaN(), 2, 0}), Error);
  EXPECT_TRUE(robot.collided());  // refused resets change nothing
  robot.Reset({5, 2, 0});
  EXPECT_FALSE(robot.collided());
  EXPECT_EQ(robot.steps(), 0u);
  const SimRobot::Motion& m = robot.Step(0.5, 0.2);  // no recovery left over from the bump
  EXPECT_EQ(m.v, 0.5);
  EXPECT_EQ(m.omega, 0.2);
}

TEST(SimRobot, RefusesANonFiniteCommandAndBadOptions) {
  const World world = testing::OneRoom(0, 0, 10, 4, {});
  SimRobot robot(world, OneSecondSteps(true), {5, 2, 0});
  EXPECT_THROW(robot.Step(std::numeric_limits<double>::infinity(), 0), Error);
  EXPECT_EQ(robot.pose().x, 5);
  EXPECT_EQ(robot.steps(), 0u);
  SimRobotOptions bad = OneSecondSteps(true);
  bad.robot.dt = 0;
  EXPECT_THROW(SimRobot(world, bad, {5, 2, 0}), Error);
  bad = OneSecondSteps(true);
  bad.camera.width = 2;
  EXPECT_THROW(SimRobot(world, bad, {5, 2, 0}), Error);
}

}  // namespace
}  // namespace robohop::simulation
