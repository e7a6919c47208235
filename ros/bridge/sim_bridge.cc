// The robohop_sim node's ROS-free core (sim_bridge.h).
#include "bridge/sim_bridge.h"

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "robohop/core/error.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/robot.h"

namespace robohop::ros_bridge {

namespace {

// The robot `eval navigation` drives, with the node's camera and step.
simulation::SimRobotOptions RobotOptionsOf(const SimBridgeOptions& o) {
  simulation::SimRobotOptions robot;
  robot.camera.width = o.width, robot.camera.height = o.height, robot.camera.hfov_deg = o.hfov_deg;
  robot.robot.dt = o.dt_s;
  robot.bumper_recovery = o.bumper_recovery;
  return robot;
}

}  // namespace

bool SimBridgeOptions::IsValid(std::string* error) const { return RobotOptionsOf(*this).IsValid(error); }

struct SimBridge::Impl {
  SimBridgeOptions options;
  simulation::World world;
  simulation::TeachRun teach;
  std::vector<SimPose> teach_poses;
  std::unique_ptr<simulation::SimRobot> robot;  // on `world`
  int goal_instance = 0;
  std::map<int, simulation::GeodesicField> fields;
};

SimBridge::SimBridge(const SimBridgeOptions& options) : impl_(std::make_unique<Impl>()) {
  RequireValid(options, "invalid simulator options");
  Impl& d = *impl_;
  d.options = options;
  simulation::WorldOptions wo;
  wo.seed = options.seed;
  d.world = simulation::World::Generate(wo);
  d.teach = simulation::PlanTeachRun(d.world, simulation::TeachOptions{});
  for (const simulation::Pose2D& p : d.teach.poses) d.teach_poses.push_back({p.x, p.y, p.yaw});
  d.robot = std::make_unique<simulation::SimRobot>(d.world, RobotOptionsOf(options), d.teach.poses.front());
}

SimBridge::~SimBridge() = default;

const cv::Mat& SimBridge::Render() { return impl_->robot->Render().bgr; }

bool SimBridge::Step(double v, double omega) {
  try {
    return impl_->robot->Step(v, omega).collided;  // refuses a non-finite command, not moving
  } catch (const Error& e) {
    throw Error(std::string("cmd_vel: ") + e.what());
  }
}

void SimBridge::Reset(const SimPose& p) {
  try {
    impl_->robot->Reset({p.x, p.y, p.yaw});
  } catch (const Error& e) {
    throw Error(std::string("reset: ") + e.what());
  }
}

void SimBridge::SetGoalInstance(int id) {
  Impl& d = *impl_;
  if (id == 0) {
    d.goal_instance = 0;
    return;
  }
  Require(d.world.FindObject(id) != nullptr, "goal instance " + std::to_string(id) + " is not an object of world seed " +
                                                  std::to_string(d.options.seed));
  if (!d.fields.count(id))
    d.fields.emplace(id, simulation::GeodesicField::ToObject(d.world, id, d.robot->options().robot.radius));
  d.goal_instance = id;
}

double SimBridge::GoalDistance() const {
  const Impl& d = *impl_;
  if (d.goal_instance == 0) return -1;
  const simulation::Pose2D& pose = d.robot->pose();
  return d.fields.at(d.goal_instance).At({pose.x, pose.y});
}

SimPose SimBridge::pose() const {
  const simulation::Pose2D& p = impl_->robot->pose();
  return {p.x, p.y, p.yaw};
}
double SimBridge::v() const { return impl_->robot->last().v; }
double SimBridge::omega() const { return impl_->robot->last().omega; }
std::uint64_t SimBridge::steps() const { return impl_->robot->steps(); }
const std::vector<SimPose>& SimBridge::teach_poses() const { return impl_->teach_poses; }
const SimBridgeOptions& SimBridge::options() const { return impl_->options; }

}  // namespace robohop::ros_bridge
