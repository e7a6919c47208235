// robohop_sim: robohop's simulator as a ROS 1 robot. Subscribes cmd_vel
// (geometry_msgs/Twist), publishes the camera image (sensor_msgs/Image,
// bgr8), the ground-truth odometry (nav_msgs/Odometry), tf odom ->
// base_link and the geodesic distance to a goal object, one step of ~dt
// simulated seconds per tick at ~rate Hz. With ~sync each tick waits (up to
// ~sync_timeout s) for the command answering its image (on
// cmd_vel_stamped, geometry_msgs/TwistStamped, stamped with the image's
// stamp, as robohop_navigator publishes it), so the loop is the one
// `eval navigation` runs, whatever the machine's speed. The simulation
// is ros_bridge::SimBridge (sim_bridge.h, ROS-free).
#include <cmath>
#include <csignal>
#include <memory>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float64.h>
#include <tf2_ros/transform_broadcaster.h>

#include "bridge/sim_bridge.h"
#include "nodes/node_common.h"
#include "robohop_ros/ResetPose.h"

namespace {

using robohop::ros_bridge::SimBridge;
using robohop::ros_bridge::SimBridgeOptions;
using robohop::ros_bridge::SimPose;


geometry_msgs::Quaternion Yaw(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2);
  q.w = std::cos(yaw / 2);
  return q;
}

class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const SimBridgeOptions& options) : sim_(options) {
    pnh.param("rate", rate_hz_, 5.0);
    pnh.param("sync", sync_, false);
    pnh.param("sync_timeout", sync_timeout_s_, 2.0);
    pnh.param<std::string>("camera_frame", camera_frame_, "camera");
    pnh.param<std::string>("odom_frame", odom_frame_, "odom");
    pnh.param<std::string>("base_frame", base_frame_, "base_link");
    if (!(rate_hz_ > 0 && rate_hz_ <= 1000)) throw std::runtime_error("~rate must be in (0, 1000] Hz");
    if (!(sync_timeout_s_ > 0)) throw std::runtime_error("~sync_timeout must be > 0 s");
    int start = 0;
    pnh.param("start_teach_index", start, 0);
    ResetTo(start, {}, 0);
    image_ = nh.advertise<sensor_msgs::Image>("image", 2);
    odom_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    distance_ = pnh.advertise<std_msgs::Float64>("goal_distance", 10);
    // With ~sync the command must answer this tick's image: cmd_vel_stamped
    // (the navigator's stamped copy) carries the image's stamp.
    if (sync_)
      cmd_ = nh.subscribe(nh.resolveName("cmd_vel") + "_stamped", 10, &SimNode::OnCmdStamped, this,
                          ros::TransportHints().tcpNoDelay());
    else
      cmd_ = nh.subscribe("cmd_vel", 10, &SimNode::OnCmd, this, ros::TransportHints().tcpNoDelay());
    reset_ = pnh.advertiseService("reset", &SimNode::OnReset, this);
  }

  void Run() {
    ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
    ros::WallTime next = ros::WallTime::now();
    const ros::WallDuration period(1.0 / rate_hz_);
    while (ros::ok() && !robohop::ros_nodes::ShutdownRequested()) {
      answered_ = false;
      PublishTick();
      next += period;
      if (sync_) {
        const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(sync_timeout_s_);
        while (!answered_ && !reset_pending_ && ros::WallTime::now() < give_up && ros::ok() && !robohop::ros_nodes::ShutdownRequested())
          queue->callAvailable(ros::WallDuration(0.01));
      }
      for (ros::WallTime now = ros::WallTime::now(); now < next && !robohop::ros_nodes::ShutdownRequested() && ros::ok(); now = ros::WallTime::now())
        queue->callAvailable(std::min(next - now, ros::WallDuration(0.01)));
      if (ros::WallTime::now() > next + period) next = ros::WallTime::now();  // fell behind: no catch-up burst
      queue->callAvailable();
      if (reset_pending_) {  // the command answered the old pose
        reset_pending_ = false;
        continue;
      }
      try {
        sim_.Step(v_, omega_);
      } catch (const std::exception& e) {
        ROS_ERROR_THROTTLE(5, "robohop_sim: %s", e.what());
      }
    }
  }

 private:
  void ResetTo(int teach_index, const SimPose& pose, int goal_instance) {
    if (teach_index >= 0) {
      if (teach_index >= int(sim_.teach_poses().size()))
        throw std::runtime_error("teach_index " + std::to_string(teach_index) + " is out of range (the teach run has " +
                                 std::to_string(sim_.teach_poses().size()) + " poses)");
      sim_.Reset(sim_.teach_poses()[teach_index]);
    } else {
      sim_.Reset(pose);
    }
    sim_.SetGoalInstance(goal_instance);
    v_ = omega_ = 0;
  }

  void PublishTick() {
    const ros::Time stamp = ros::Time::now();
    tick_stamp_ = stamp;
    const SimPose p = sim_.pose();
    nav_msgs::Odometry odom;
    odom.header.stamp = stamp;
    odom.header.frame_id = odom_frame_;
    odom.child_frame_id = base_frame_;
    odom.pose.pose.position.x = p.x;
    odom.pose.pose.position.y = p.y;
    odom.pose.pose.orientation = Yaw(p.yaw);
    odom.twist.twist.linear.x = sim_.v();
    odom.twist.twist.angular.z = sim_.omega();
    odom_.publish(odom);
    geometry_msgs::TransformStamped tf;
    tf.header = odom.header;
    tf.child_frame_id = base_frame_;
    tf.transform.translation.x = p.x;
    tf.transform.translation.y = p.y;
    tf.transform.rotation = odom.pose.pose.orientation;
    tf_.sendTransform(tf);
    std_msgs::Float64 d;
    d.data = sim_.GoalDistance();
    distance_.publish(d);
    const cv::Mat& bgr = sim_.Render();
    image_.publish(robohop::ros_nodes::BgrImageMsg(bgr, stamp, camera_frame_));
  }

  void OnCmdStamped(const geometry_msgs::TwistStampedConstPtr& msg) {
    if (msg->header.stamp != tick_stamp_) {  // a safety zero (stop, timeout): stop now
      if (msg->twist.linear.x == 0 && msg->twist.angular.z == 0) v_ = omega_ = 0;
      return;
    }
    v_ = msg->twist.linear.x;
    omega_ = msg->twist.angular.z;
    answered_ = true;
    ++commands_;
  }

  void OnCmd(const geometry_msgs::TwistConstPtr& msg) {
    v_ = msg->linear.x;
    omega_ = msg->angular.z;
    ++commands_;
  }

  bool OnReset(robohop_ros::ResetPose::Request& req, robohop_ros::ResetPose::Response& res) {
    try {
      ResetTo(req.teach_index, {req.x, req.y, req.yaw}, req.goal_instance);
      reset_pending_ = true;
      res.success = true;
      const SimPose p = sim_.pose();
      res.message = "pose " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.yaw);
      res.goal_distance = sim_.GoalDistance();
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    res.stamp = ros::Time::now();
    return true;
  }

  SimBridge sim_;
  double rate_hz_ = 5, sync_timeout_s_ = 2;
  bool sync_ = false, reset_pending_ = false, answered_ = false;
  ros::Time tick_stamp_;
  double v_ = 0, omega_ = 0;
  std::uint64_t commands_ = 0;
  std::string camera_frame_, odom_frame_, base_frame_;
  ros::Publisher image_, odom_, distance_;
  ros::Subscriber cmd_;
  ros::ServiceServer reset_;
  tf2_ros::TransformBroadcaster tf_;
};

}  // namespace

int main(int argc, char** argv) {
  robohop::ros_nodes::InitNode(argc, argv, "robohop_sim");
  ros::NodeHandle nh, pnh("~");
  // The simulator's options, every declared field by its name (~seed,
  // ~dt, ~width, ~height, ~hfov_deg, ~bumper_recovery, ~rooms, ~radius, ...).
  SimBridgeOptions o;
  for (const std::string& name : robohop::ros_bridge::SimOptionNames()) {
    double value = 0;
    if (pnh.getParam(name, value)) o.options[name] = value;
    else if (int i = 0; pnh.getParam(name, i)) o.options[name] = i;
    else if (bool b = false; pnh.getParam(name, b)) o.options[name] = b;
  }
  std::unique_ptr<SimNode> node;
  try {
    node = std::make_unique<SimNode>(nh, pnh, o);
  } catch (const std::exception& e) {
    ROS_FATAL("robohop_sim: %s", e.what());
    return 1;
  }
  node->Run();
  ros::shutdown();
  return 0;
}
