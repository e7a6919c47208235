// The robohop_sim node's ROS-free core (sim_bridge.h).
#include "bridge/sim_bridge.h"

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "robohop/core/error.h"
#include "robohop/core/fields.h"
#include "robohop/simulation/indoor_world.h"
#include "robohop/simulation/robot.h"

namespace robohop::ros_bridge {

namespace {

// The simulator's options from their names (fields::SetByName: unknown,
// non-integer or non-flag values refused naming the option).
simulation::SimWorldOptions OptionsOf(const SimBridgeOptions& o) {
  simulation::SimWorldOptions options;
  for (const auto& [name, value] : o.options) fields::SetByName(options, name, value, "simulator option");
  return options;
}

}  // namespace

std::vector<std::string> SimOptionNames() { return fields::Names<simulation::SimWorldOptions>(); }

bool SimBridgeOptions::IsValid(std::string* error) const {
  try {
    return OptionsOf(*this).IsValid(error);
  } catch (const Error& e) {
    if (error) *error = e.what();
    return false;
  }
}

struct SimBridge::Impl {
  SimBridgeOptions options;
  simulation::SimWorldOptions sim;  // options, typed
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
  d.sim = OptionsOf(options);
  d.world = simulation::World::Generate(d.sim.world);
  d.teach = simulation::PlanTeachRun(d.world, simulation::TeachOptions{});
  for (const simulation::Pose2D& p : d.teach.poses) d.teach_poses.push_back({p.x, p.y, p.yaw});
  d.robot = std::make_unique<simulation::SimRobot>(d.world, d.sim.robot, d.teach.poses.front());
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
                                                  std::to_string(d.sim.world.seed));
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
