// The ROS-free core of the robohop_sim node: robohop's simulator as a
// robot. A seeded world (simulation::World::Generate), its teach run, and the
// robot `eval navigation` and `navigate --sim` drive (simulation::SimRobot: a
// camera, the unicycle with collisions, the bumper reflex), one fixed step
// of dt per Step(). For the
// evaluation of episodes it also gives the geodesic distance to a goal
// object, as `eval navigation` measures success.
//
// C++17, standard library and OpenCV core only (see navigator_bridge.h).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop::ros_bridge {

// simulation::SimWorldOptions by name (SimOptionNames(): seed, rooms,
// min_objects, max_objects, cell_size, change, change_seed, width, height, hfov_deg, height_m,
// radius, dt, max_v, max_omega, bumper_recovery; the node's parameters
// ~seed, ~dt, ~width, ...); unset ones keep their defaults (world seed 1,
// 320 x 240 at 120 deg, 0.2 s per step, the bumper reflex `eval navigation`
// applies), the ranges are its IsValid. One declaration: the simulator's.
struct SimBridgeOptions {
  std::map<std::string, double> options;
  // Throws nothing; names the option at fault.
  bool IsValid(std::string* error) const;
};

// Every name SimBridgeOptions::options accepts, in declaration order.
std::vector<std::string> SimOptionNames();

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
  // Drives one step of dt with the command (clamped to the robot's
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
