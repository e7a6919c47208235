// The one conversion of a BGR 8-bit image to sensor_msgs/Image ("bgr8"),
// shared by the nodes and the teach-bag writer. Incoming images go the other
// way through robohop's RawImageToBgr (ros/bridge).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>
#include <ros/time.h>
#include <sensor_msgs/Image.h>

namespace robohop::ros_nodes {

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
