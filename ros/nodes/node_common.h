// What the ROS nodes share: start-up with robohop's own SIGINT/SIGTERM
// handling (so a node can publish its last zero command before it goes), and
// the one conversion of a BGR 8-bit image to sensor_msgs/Image ("bgr8"),
// used by the nodes and the teach-bag writer. Incoming images go the other
// way through robohop's RawImageToBgr (ros/bridge).
#pragma once

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>
#include <ros/init.h>
#include <ros/time.h>
#include <sensor_msgs/Image.h>

namespace robohop::ros_nodes {

inline volatile std::sig_atomic_t g_shutdown_requested = 0;

// ros::init without roscpp's SIGINT handler; SIGINT and SIGTERM set the flag
// ShutdownRequested() reads, and the node's loop ends on it.
inline void InitNode(int& argc, char** argv, const std::string& name) {
  ros::init(argc, argv, name, ros::init_options::NoSigintHandler);
  auto on_signal = [](int) { g_shutdown_requested = 1; };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

inline bool ShutdownRequested() { return g_shutdown_requested != 0; }

inline sensor_msgs::Image BgrImageMsg(const cv::Mat& bgr, const ros::Time& stamp, const std::string& frame_id) {
  CV_Assert(bgr.type() == CV_8UC3);
  sensor_msgs::Image m;
  m.header.stamp = stamp;
  m.header.frame_id = frame_id;
  m.encoding = "bgr8";
  m.width = static_cast<std::uint32_t>(bgr.cols);
  m.height = static_cast<std::uint32_t>(bgr.rows);
  m.step = static_cast<std::uint32_t>(bgr.cols * 3);
  m.data.resize(static_cast<std::size_t>(m.step) * m.height);
  for (int y = 0; y < bgr.rows; ++y) {  // rows may be padded in a submatrix
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(y);
    std::copy(row, row + m.step, m.data.begin() + static_cast<std::ptrdiff_t>(y) * m.step);
  }
  return m;
}

}  // namespace robohop::ros_nodes
