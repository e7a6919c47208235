// The simulated robot base's bumper reflex, outside the controllers: after
// a blocked translation the base turns in place kTurnSteps steps (at full
// rate, the way the command was turning) and then drives straight
// kStraightSteps steps; blocked again while recovering, it turns further
// the same way. simulation::SimRobot (robot.h) applies it to every command: the
// robot that `navigate --sim`, `eval navigation`, the ROS simulator node and
// Python drive.
#pragma once

namespace robohop::simulation {

class BumperReflex {
 public:
  static constexpr int kTurnSteps = 3, kStraightSteps = 3;

  // Overrides (v, omega) while recovering; `collided` says whether the
  // previous step's translation was blocked; max_omega in rad/s.
  void Apply(bool collided, double max_omega, double* v, double* omega);
  // Forgets a recovery in progress (a new episode, a reset pose).
  void Reset() { recovery_ = 0, sign_ = 1; }
  bool recovering() const { return recovery_ > 0; }

 private:
  int recovery_ = 0;  // steps left (turn, then straight)
  double sign_ = 1;
};

}  // namespace robohop::simulation
