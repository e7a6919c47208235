// The ROS-free core of the robohop_sim node: robohop's simulator as a
// robot. A seeded world (simulation::World::Generate), its teach run, and the
// robot `eval navigation` and `navigate --sim` drive (simulation::SimRobot: a
// camera, the unicycle with collisions, the bumper reflex), one fixed step
// of dt_s per Step(). For the
// evaluation of episodes it also gives the geodesic distance to a goal
// object, as `eval navigation` measures success.
//
// C++17, standard library and OpenCV core only (see navigator_bridge.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop::ros_bridge {

struct SimBridgeOptions {
  std::uint32_t seed = 1;       // world seed
  double dt_s = 0.2;            // simulated seconds per step, (0, 10]
  int width = 320, height = 240;  // camera image
  double hfov_deg = 120;
  bool bumper_recovery = true;  // the reflex `eval navigation` applies
  bool IsValid(std::string* error) const;
};

struct SimPose {
  double x = 0, y = 0, yaw = 0;  // m, m, rad (world frame: x right, y up, yaw counter-clockwise)
};

class SimBridge {
 public:
  // Generates the world and plans its teach run (seconds); starts at the
  // teach run's first pose. Throws robohop::Error on invalid options.
  explicit SimBridge(const SimBridgeOptions& options);
  ~SimBridge();

  // The camera image at the current pose (BGR 8-bit, valid until the next call).
  const cv::Mat& Render();
  // Drives one step of dt_s with the command (clamped to the robot's
  // limits, through the bumper reflex); returns whether it collided.
  bool Step(double v, double omega);
  // Moves the robot (throws naming the pose when it is not free space) and
  // forgets any bumper recovery; the step counter restarts.
  void Reset(const SimPose& pose);
  // The geodesic distance (m) from the robot to this object instance, as
  // `eval navigation` measures success; 0 clears it. Throws naming an id
  // that is not an object.
  void SetGoalInstance(int instance_id);
  // Distance to the goal instance (m); negative when none is set,
  // +infinity when unreachable.
  double GoalDistance() const;

  SimPose pose() const;
  double v() const;      // the velocity applied in the last step (m/s)
  double omega() const;  // (rad/s)
  std::uint64_t steps() const;  // since the last reset
  const std::vector<SimPose>& teach_poses() const;
  const SimBridgeOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace robohop::ros_bridge
