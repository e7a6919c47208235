// Internal: the table of entry points of librobohop_rosbag.so, the plugin
// that reads ROS 1 bags with Debian's rosbag_storage (built from ros/ when
// ROS is found), so that the robohop binary never links ROS. The plugin
// hands over the messages' bytes; decoding stays in core (image_io.h).
// The ABI is robohop's own C++ (same compiler); this header is C++17 and
// standard-library only, as the plugin's ROS translation unit needs.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace robohop::internal {

inline constexpr int kRosbagAbi = 1;

// One image message as stored: sensor_msgs/Image (compressed = false:
// encoding, width, height, step, data) or sensor_msgs/CompressedImage
// (compressed = true: format, data).
struct BagImageMessage {
  bool compressed = false;
  std::string encoding;  // Image.encoding, or CompressedImage.format
  std::uint32_t width = 0, height = 0, step = 0;
  std::vector<std::uint8_t> data;
  double header_stamp_s = 0;  // header.stamp (0 when unset)
  double bag_time_s = 0;      // when it was recorded
  std::size_t index = 0;      // position among the topic's messages, in time order
};

struct RosbagApi {
  int abi = kRosbagAbi;
  // Calls on_message for every `every`-th message (the first, then every
  // N-th) of `topic` in time order. Returns false with *error set when the
  // bag cannot be read, the topic is absent or not an image type.
  bool (*read_images)(const std::string& path, const std::string& topic, int every,
                      const std::function<void(BagImageMessage&&)>& on_message, std::string* error) = nullptr;
};

}  // namespace robohop::internal

extern "C" const robohop::internal::RosbagApi* robohop_rosbag_api();
