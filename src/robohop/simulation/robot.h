// The simulated robot: a camera on a unicycle base in a World, the base
// with its collisions and its bumper reflex (BumperReflex), one fixed step
// of dt per command. This is the one robot every front end drives:
// `navigate --sim`, `eval navigation`, the ROS simulator node
// (ros/bridge/sim_bridge.h) and Python's robohop.sim.Robot, so the same
// commands from the same pose give the same trajectory in all of them.
//
//   simulation::SimRobot robot(world, simulation::SimRobotOptions{}, teach.poses.front());
//   for (...) {
//     const navigation::NavigationStep s = navigator.Step(robot.Render().bgr);
//     if (s.Final()) break;              // a final command is not driven
//     robot.Step(s.command.v, s.command.omega);
//   }
#pragma once

#include <cstdint>
#include <string>

#include "robohop/simulation/bumper_reflex.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop::simulation {

// What the robot is (the world is given to it).
struct SimRobotOptions {
  CameraOptions camera;         // the camera on the robot (320 x 240, 120 deg)
  RobotOptions robot;           // the unicycle base: radius, dt, |v| and |omega| limits
  bool bumper_recovery = true;  // BumperReflex on every command (false: the bare unicycle)

  template <class V>
  void Describe(V& v) {
    v.Group("camera", camera);
    v.Group("robot", robot);
    v(bumper_recovery, {.name = "bumper_recovery",
                        .doc = "the bumper reflex on every command (false: the bare unicycle)"});
  }
  bool IsValid(std::string* error) const;
};

// A simulated robot in its world as one flat set of options, each field by
// its own declared name: the world's (seed, rooms, min_objects,
// max_objects, cell_size), the camera's (width, height, hfov_deg,
// height_m), the unicycle's (radius, dt, max_v, max_omega) and
// bumper_recovery. Python's sim.World keywords and the ROS sim node's
// parameters (~seed, ~dt, ~width, ...) are these names.
struct SimWorldOptions {
  WorldOptions world;
  SimRobotOptions robot;

  template <class V>
  void Describe(V& v) {
    Flat<V> flat{v};
    world.Describe(flat);
    robot.Describe(flat);
  }
  bool IsValid(std::string* error) const { return world.IsValid(error) && robot.IsValid(error); }

 private:
  // A visitor that describes nested groups' fields without their prefix.
  template <class V>
  struct Flat {
    V& v;
    template <class T>
    void operator()(T& member, const fields::Spec& spec) {
      v(member, spec);
    }
    template <class S>
    void Group(const char*, S& nested) {
      nested.Describe(*this);
    }
  };
};

class SimRobot {
 public:
  // At `start` (not checked: a start that is not free space does not
  // translate, as StepUnicycle). The world must outlive the robot; several
  // robots may share one world (it is read only). Throws robohop::Error on
  // invalid options.
  SimRobot(const World& world, const SimRobotOptions& options, const Pose2D& start);

  // What the camera sees at the current pose (valid until the next Render).
  const RenderedFrame& Render();

  // What one Step did.
  struct Motion {
    Pose2D pose;            // after the step
    bool collided = false;  // its translation was blocked (the rotation still applied)
    double v = 0, omega = 0;  // the command applied: through the reflex, clamped to options.robot's limits
  };
  // Drives one step of dt with (v, omega): through the bumper reflex (when
  // on: after a blocked step it overrides the command, BumperReflex), then
  // the unicycle (StepUnicycle). Throws robohop::Error on a non-finite
  // command (the robot does not move).
  const Motion& Step(double v, double omega);

  // Moves the robot to `pose` and forgets any recovery in progress and the
  // last collision; the step count restarts. Throws robohop::Error naming
  // the pose when it is not finite or not free space for the base's disc.
  void Reset(const Pose2D& pose);

  const Pose2D& pose() const { return last_.pose; }
  bool collided() const { return last_.collided; }  // the last step's
  const Motion& last() const { return last_; }       // the last step (zero command before any)
  std::uint64_t steps() const { return steps_; }     // since construction or Reset
  const World& world() const { return world_; }
  const SimRobotOptions& options() const { return options_; }

 private:
  const World& world_;
  SimRobotOptions options_;
  Renderer renderer_;
  BumperReflex reflex_;
  Motion last_;
  std::uint64_t steps_ = 0;
};

}  // namespace robohop::simulation
