// Camera images from a ROS 1 bag (a recorded drive), for `robohop map
// --bag`: read through the plugin librobohop_rosbag.so (built when ROS is
// found; override with ROBOHOP_ROSBAG_PLUGIN), so robohop itself never
// links ROS.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop {

struct BagImage {
  cv::Mat bgr;            // CV_8UC3
  double stamp_s = 0;     // header.stamp, or the record time when the header has none
  std::size_t index = 0;  // position among the topic's messages (time order)
};

// The images of `topic` (sensor_msgs/Image: bgr8, rgb8, bgra8, rgba8,
// mono8, mono16; or sensor_msgs/CompressedImage) in time order, every
// `every`-th from the first (every >= 1). Throws robohop::Error naming the
// bag and topic: a missing or corrupt bag, a topic that is absent, empty or
// not images, an undecodable image, or no ROS plugin (with how to get it).
std::vector<BagImage> ReadBagImages(const std::string& path, const std::string& topic, int every);

}  // namespace robohop
