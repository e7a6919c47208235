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

// Where a frame of `map --bag` came from, as its Frame::source_path records
// it: "BAG:TOPIC#INDEX@STAMP" (e.g. "/data/drive.bag:/camera/image#12@3.500000").
struct BagSource {
  std::string bag, topic;
  std::size_t index = 0;
  double stamp_s = 0;
};
std::string FormatBagSource(const BagSource& source);
// The BagSource of such a source_path, or false when it is not one (an
// image file path). Topics hold no ':', '#' or '@', so the string is split
// from the right and a bag path may hold any character.
bool ParseBagSource(const std::string& source_path, BagSource* out);

// The image of message `index` of `topic` (as ReadBagImages numbers them).
// Reads the bag's index and decodes only that message (the plugin hands
// over at most one other, message 0, which is not decoded). Throws robohop::Error like ReadBagImages, and when the topic has
// no message `index`.
cv::Mat ReadBagImage(const std::string& path, const std::string& topic, std::size_t index);

}  // namespace robohop
