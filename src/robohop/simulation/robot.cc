// The simulated robot (robot.h).
#include "robohop/simulation/robot.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "robohop/core/error.h"

namespace robohop::simulation {

bool SimRobotOptions::IsValid(std::string* error) const { return camera.IsValid(error) && robot.IsValid(error); }

namespace {

const SimRobotOptions& Checked(const SimRobotOptions& options) {
  RequireValid(options, "invalid simulated robot options");
  return options;
}

}  // namespace

SimRobot::SimRobot(const World& world, const SimRobotOptions& options, const Pose2D& start)
    : world_(world), options_(Checked(options)), renderer_(world, options_.camera) {
  last_.pose = start;
}

const RenderedFrame& SimRobot::Render() { return renderer_.Render(last_.pose); }

const SimRobot::Motion& SimRobot::Step(double v, double omega) {
  Require(std::isfinite(v) && std::isfinite(omega),
          fmt::format("simulated robot: the command (v {}, omega {}) is not finite", v, omega));
  const RobotOptions& base = options_.robot;
  if (options_.bumper_recovery) reflex_.Apply(last_.collided, base.max_omega, &v, &omega);
  const StepResult r = StepUnicycle(world_, last_.pose, v, omega, base);
  last_.pose = r.pose;
  last_.collided = r.collided;
  last_.v = std::clamp(v, -base.max_v, base.max_v);
  last_.omega = std::clamp(omega, -base.max_omega, base.max_omega);
  ++steps_;
  return last_;
}

void SimRobot::Reset(const Pose2D& p) {
  Require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw),
          fmt::format("pose ({}, {}, {}) is not finite", p.x, p.y, p.yaw));
  Require(world_.IsFree(p.x, p.y, options_.robot.radius),
          fmt::format("pose ({:.2f}, {:.2f}) is not free space for a robot of radius {} m", p.x, p.y,
                      options_.robot.radius));
  last_ = Motion{};
  last_.pose = p;
  reflex_.Reset();
  steps_ = 0;
}

}  // namespace robohop::simulation
