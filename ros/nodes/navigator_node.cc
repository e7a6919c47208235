// robohop_navigator: the RoboHop closed loop as a ROS 1 node. Images in
// (sensor_msgs/Image or CompressedImage), geometry_msgs/Twist out, a status
// topic, an annotated image, services to load a map, set a goal and stop.
// All of it is ros_bridge::NavigatorBridge (navigator_bridge.h, ROS-free);
// this file only converts messages and parameters. README "ROS" lists the
// topics, services and parameters.
#include <csignal>
#include <string>
#include <vector>

#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>

#include "bridge/navigator_bridge.h"
#include "nodes/node_common.h"
#include "robohop_ros/LoadMap.h"
#include "robohop_ros/NavigatorStatus.h"
#include "robohop_ros/SetGoal.h"

namespace {

using robohop::ros_bridge::BridgeCommand;
using robohop::ros_bridge::NavigatorBridge;
using robohop::ros_bridge::NavigatorBridgeOptions;


class NavigatorNode {
 public:
  NavigatorNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const NavigatorBridgeOptions& options)
      : bridge_(options) {
    std::string map_path, image_topic, cmd_topic;
    bool compressed = false;
    pnh.param<std::string>("image_topic", image_topic, "image");
    pnh.param<std::string>("cmd_vel_topic", cmd_topic, "cmd_vel");
    pnh.param("compressed", compressed, false);
    cmd_ = nh.advertise<geometry_msgs::Twist>(cmd_topic, 10);
    // The same command stamped with the image it answers (the simulator's
    // lockstep matches them; loggers can measure latency).
    cmd_stamped_ = nh.advertise<geometry_msgs::TwistStamped>(nh.resolveName(cmd_topic) + "_stamped", 10);
    status_ = pnh.advertise<robohop_ros::NavigatorStatus>("status", 10);
    annotated_ = pnh.advertise<sensor_msgs::Image>("annotated", 2);
    // Remapping `image` renames the raw topic; the compressed one is its
    // image_transport sibling, IMAGE/compressed.
    image_topic_ = nh.resolveName(image_topic) + (compressed ? "/compressed" : "");
    if (compressed) compressed_sub_ = nh.subscribe(image_topic_, 2, &NavigatorNode::OnCompressed, this);
    else image_sub_ = nh.subscribe(image_topic_, 2, &NavigatorNode::OnImage, this, ros::TransportHints().tcpNoDelay());
    load_ = pnh.advertiseService("load_map", &NavigatorNode::OnLoadMap, this);
    goal_ = pnh.advertiseService("set_goal", &NavigatorNode::OnSetGoal, this);
    stop_ = pnh.advertiseService("stop", &NavigatorNode::OnStop, this);
    if (pnh.getParam("map", map_path) && !map_path.empty()) ROS_INFO("%s", bridge_.LoadMap(map_path).c_str());
    std::vector<int> goal_nodes;
    if (pnh.getParam("goal_nodes", goal_nodes) && !goal_nodes.empty()) {
      bridge_.SetGoalNodes(std::vector<std::uint32_t>(goal_nodes.begin(), goal_nodes.end()));
    }
  }

  // Safety: no image within the timeout while a goal is active.
  void CheckTimeout() {
    if (auto c = bridge_.CheckImageTimeout(ros::WallTime::now().toSec())) {
      if (!timeout_reported_) ROS_WARN("robohop_navigator: %s on %s: zero command", c->status.reason.c_str(), image_topic_.c_str());
      timeout_reported_ = true;
      Publish(*c, ros::Time::now());
    }
  }

  void PublishZero() {
    cmd_.publish(geometry_msgs::Twist());
    geometry_msgs::TwistStamped t;
    t.header.stamp = ros::Time::now();
    cmd_stamped_.publish(t);
  }

 private:
  void Step(const cv::Mat& bgr, const ros::Time& stamp) {
    timeout_reported_ = false;
    const BridgeCommand c = bridge_.OnImage(bgr, ros::WallTime::now().toSec());
    Publish(c, stamp);
    if (annotated_.getNumSubscribers() > 0) {
      const cv::Mat vis = bridge_.Annotated();
      if (!vis.empty()) {
        annotated_.publish(robohop::ros_nodes::BgrImageMsg(vis, stamp, frame_id_));
      }
    }
  }

  void OnImage(const sensor_msgs::ImageConstPtr& msg) {
    try {
      frame_id_ = msg->header.frame_id;
      Step(robohop::ros_bridge::ImageFromRaw(msg->encoding, msg->width, msg->height, msg->step, msg->data.data(),
                                             msg->data.size(), image_topic_),
           msg->header.stamp);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(5, "robohop_navigator: %s", e.what());
      PublishZero();  // an image we cannot use is no reason to keep driving
    }
  }

  void OnCompressed(const sensor_msgs::CompressedImageConstPtr& msg) {
    try {
      frame_id_ = msg->header.frame_id;
      Step(robohop::ros_bridge::ImageFromCompressed(msg->data, image_topic_), msg->header.stamp);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(5, "robohop_navigator: %s", e.what());
      PublishZero();
    }
  }

  void Publish(const BridgeCommand& c, const ros::Time& stamp) {
    geometry_msgs::Twist t;
    t.linear.x = c.v;
    t.angular.z = c.omega;
    cmd_.publish(t);
    geometry_msgs::TwistStamped ts;
    ts.header.stamp = stamp;
    ts.header.frame_id = frame_id_;
    ts.twist = t;
    cmd_stamped_.publish(ts);
    robohop_ros::NavigatorStatus s;
    s.header.stamp = stamp;
    s.state = c.status.state;
    s.reason = c.status.reason;
    s.localized_frame = c.status.localized_frame;
    s.localized_session = c.status.localized_session;
    s.localized_session_id = c.status.localized_session_id;
    s.localized_session_name = c.status.localized_session_name;
    s.matches = c.status.matches;
    s.path_length = c.status.path_length;
    s.step = c.status.step;
    s.final = c.status.final;
    s.step_time = c.status.step_time_s;
    s.v = c.v;
    s.omega = c.omega;
    s.map = c.status.map;
    s.goals = c.status.goals;
    status_.publish(s);
  }

  bool OnLoadMap(robohop_ros::LoadMap::Request& req, robohop_ros::LoadMap::Response& res) {
    try {
      res.message = bridge_.LoadMap(req.path);
      res.success = true;
      PublishZero();  // the goal is gone with the old map
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
      ROS_ERROR("robohop_navigator: load_map refused, keeping %s: %s",
                bridge_.status().map.empty() ? "no map" : bridge_.status().map.c_str(), e.what());
    }
    return true;
  }

  bool OnSetGoal(robohop_ros::SetGoal::Request& req, robohop_ros::SetGoal::Response& res) {
    try {
      const int given = int(!req.nodes.empty()) + int(req.use_frame_segment) + int(!req.text.empty());
      if (given != 1) throw std::runtime_error("set_goal: give exactly one of nodes, use_frame_segment with frame and segment, text");
      if (!req.nodes.empty()) res.goal_nodes = bridge_.SetGoalNodes(req.nodes);
      else if (req.use_frame_segment) res.goal_nodes = bridge_.SetGoalFrameSegment(req.frame, req.segment);
      else res.goal_nodes = bridge_.SetGoalText(req.text);
      res.success = true;
      res.message = "goal set: " + std::to_string(res.goal_nodes.size()) + " node(s)";
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
      ROS_ERROR("robohop_navigator: set_goal refused: %s", e.what());
    }
    return true;
  }

  bool OnStop(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    bridge_.Stop();
    PublishZero();
    res.success = true;
    res.message = "stopped";
    return true;
  }

  NavigatorBridge bridge_;
  ros::Publisher cmd_, cmd_stamped_, status_, annotated_;
  ros::Subscriber image_sub_, compressed_sub_;
  ros::ServiceServer load_, goal_, stop_;
  std::string image_topic_, frame_id_;
  bool timeout_reported_ = false;
};

NavigatorBridgeOptions ReadOptions(ros::NodeHandle& pnh) {
  NavigatorBridgeOptions o;
  pnh.param<std::string>("mode", o.mode, o.mode);
  pnh.param("image_timeout", o.image_timeout_s, o.image_timeout_s);
  pnh.param<std::string>("clip_model", o.clip_model, o.clip_model);
  pnh.param<std::string>("device", o.device, o.device);
  // Navigation map and controller options, every declared field:
  // ~layers, ~stuff_area_fraction, ..., ~continuous/tau, ~discrete/kp,
  // ~navigator/max_unlocalized_steps, ...
  auto read = [&](const std::string& name, std::map<std::string, double>& into) {
    const std::string param = robohop::ros_bridge::ParameterName(name);
    double value = 0;
    if (pnh.getParam(param, value)) into[name] = value;
    else if (int i = 0; pnh.getParam(param, i)) into[name] = i;
    else if (bool b = false; pnh.getParam(param, b)) into[name] = b;
  };
  for (const std::string& name : robohop::ros_bridge::NavigationMapOptionNames()) read(name, o.navigation_map);
  for (const std::string& name : robohop::ros_bridge::ControllerOptionNames()) read(name, o.controller);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  robohop::ros_nodes::InitNode(argc, argv, "robohop_navigator");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<NavigatorNode> node;
  try {
    node = std::make_unique<NavigatorNode>(nh, pnh, ReadOptions(pnh));
  } catch (const std::exception& e) {
    ROS_FATAL("robohop_navigator: %s", e.what());
    return 1;
  }
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  while (ros::ok() && !robohop::ros_nodes::ShutdownRequested()) {
    queue->callAvailable(ros::WallDuration(0.02));
    node->CheckTimeout();
  }
  // Safety on shutdown: the last command is a stop.
  node->PublishZero();
  ros::WallDuration(0.2).sleep();
  ros::shutdown();
  return 0;
}
