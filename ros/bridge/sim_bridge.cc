// The robohop_sim node's ROS-free core (sim_bridge.h).
#include "bridge/sim_bridge.h"

#include <cmath>
#include <map>

#include <fmt/format.h>

#include "robohop/core/error.h"
#include "robohop/simulation/bumper_reflex.h"
#include "robohop/simulation/indoor_world.h"

namespace robohop::ros_bridge {

bool SimBridgeOptions::IsValid(std::string* error) const {
  sim::CameraOptions camera;
  camera.width = width, camera.height = height, camera.hfov_deg = hfov_deg;
  if (!camera.IsValid(error)) return false;
  sim::RobotOptions robot;
  robot.dt = dt_s;
  return robot.IsValid(error);
}

struct SimBridge::Impl {
  SimBridgeOptions options;
  sim::World world;
  sim::TeachRun teach;
  std::vector<SimPose> teach_poses;
  std::unique_ptr<sim::Renderer> renderer;
  sim::RobotOptions robot;
  sim::BumperReflex reflex;
  sim::Pose2D pose;
  bool collided = false;
  double v = 0, omega = 0;
  std::uint64_t steps = 0;
  int goal_instance = 0;
  std::map<int, sim::GeodesicField> fields;
};

SimBridge::SimBridge(const SimBridgeOptions& options) : impl_(std::make_unique<Impl>()) {
  RequireValid(options, "invalid simulator options");
  Impl& d = *impl_;
  d.options = options;
  sim::WorldOptions wo;
  wo.seed = options.seed;
  d.world = sim::World::Generate(wo);
  d.teach = sim::PlanTeachRun(d.world, sim::TeachOptions{});
  for (const sim::Pose2D& p : d.teach.poses) d.teach_poses.push_back({p.x, p.y, p.yaw});
  sim::CameraOptions camera;
  camera.width = options.width, camera.height = options.height, camera.hfov_deg = options.hfov_deg;
  d.renderer = std::make_unique<sim::Renderer>(d.world, camera);
  d.robot.dt = options.dt_s;
  d.pose = d.teach.poses.front();
}

SimBridge::~SimBridge() = default;

const cv::Mat& SimBridge::Render() { return impl_->renderer->Render(impl_->pose).bgr; }

bool SimBridge::Step(double v, double omega) {
  Impl& d = *impl_;
  Require(std::isfinite(v) && std::isfinite(omega), "cmd_vel: not a finite command");
  if (d.options.bumper_recovery) d.reflex.Apply(d.collided, d.robot.max_omega, &v, &omega);
  const sim::StepResult r = sim::StepUnicycle(d.world, d.pose, v, omega, d.robot);
  d.v = std::clamp(v, -d.robot.max_v, d.robot.max_v);
  d.omega = std::clamp(omega, -d.robot.max_omega, d.robot.max_omega);
  d.pose = r.pose;
  d.collided = r.collided;
  ++d.steps;
  return r.collided;
}

void SimBridge::Reset(const SimPose& p) {
  Impl& d = *impl_;
  Require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw), "reset: pose is not finite");
  Require(d.world.IsFree(p.x, p.y, d.robot.radius),
          fmt::format("reset: pose ({:.2f}, {:.2f}) is not free space for a robot of radius {} m", p.x, p.y,
                      d.robot.radius));
  d.pose = {p.x, p.y, p.yaw};
  d.reflex.Reset();
  d.collided = false;
  d.v = d.omega = 0;
  d.steps = 0;
}

void SimBridge::SetGoalInstance(int id) {
  Impl& d = *impl_;
  if (id == 0) {
    d.goal_instance = 0;
    return;
  }
  Require(d.world.FindObject(id) != nullptr, "goal instance " + std::to_string(id) + " is not an object of world seed " +
                                                  std::to_string(d.options.seed));
  if (!d.fields.count(id)) d.fields.emplace(id, sim::GeodesicField::ToObject(d.world, id, d.robot.radius));
  d.goal_instance = id;
}

double SimBridge::GoalDistance() const {
  const Impl& d = *impl_;
  if (d.goal_instance == 0) return -1;
  return d.fields.at(d.goal_instance).At({d.pose.x, d.pose.y});
}

SimPose SimBridge::pose() const { return {impl_->pose.x, impl_->pose.y, impl_->pose.yaw}; }
double SimBridge::v() const { return impl_->v; }
double SimBridge::omega() const { return impl_->omega; }
std::uint64_t SimBridge::steps() const { return impl_->steps; }
const std::vector<SimPose>& SimBridge::teach_poses() const { return impl_->teach_poses; }
const SimBridgeOptions& SimBridge::options() const { return impl_->options; }

}  // namespace robohop::ros_bridge
