// librobohop_rosbag.so: ROS 1 bags read with Debian's rosbag_storage for
// `robohop map --bag` (src/robohop/core/rosbag_plugin.h). Only this file
// and the nodes include ROS headers; it is C++17 (ROS 1's generated
// messages are not C++20).
#include <exception>
#include <string>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include "robohop/core/rosbag_plugin.h"

namespace {

using robohop::internal::BagImageMessage;

bool ReadImages(const std::string& path, const std::string& topic, int every,
                const std::function<void(BagImageMessage&&)>& on_message, std::string* error) {
  try {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Read);
    rosbag::View all(bag);
    bool found = false;
    std::string type;
    for (const rosbag::ConnectionInfo* c : all.getConnections())
      if (c->topic == topic) found = true, type = c->datatype;
    if (!found) {
      std::string topics;
      for (const rosbag::ConnectionInfo* c : all.getConnections())
        if (topics.find(" " + c->topic + " ") == std::string::npos) topics += " " + c->topic + " ";
      *error = "topic " + topic + " is not in the bag (it has:" + (topics.empty() ? std::string(" none") : topics) + ")";
      return false;
    }
    if (type != "sensor_msgs/Image" && type != "sensor_msgs/CompressedImage") {
      *error = "topic " + topic + " holds " + type + ", not sensor_msgs/Image or sensor_msgs/CompressedImage";
      return false;
    }
    rosbag::View view(bag, rosbag::TopicQuery(topic));  // time order
    std::size_t index = 0;
    for (const rosbag::MessageInstance& m : view) {
      const std::size_t i = index++;
      if (i % static_cast<std::size_t>(every) != 0) continue;
      BagImageMessage out;
      out.index = i;
      out.bag_time_s = m.getTime().toSec();
      if (const auto img = m.instantiate<sensor_msgs::Image>()) {
        out.encoding = img->encoding;
        out.width = img->width, out.height = img->height, out.step = img->step;
        out.data = img->data;
        out.header_stamp_s = img->header.stamp.toSec();
      } else if (const auto jpg = m.instantiate<sensor_msgs::CompressedImage>()) {
        out.compressed = true;
        out.encoding = jpg->format;
        out.data = jpg->data;
        out.header_stamp_s = jpg->header.stamp.toSec();
      } else {
        *error = "message " + std::to_string(i) + " on " + topic + " is not an image";
        return false;
      }
      on_message(std::move(out));
    }
    return true;
  } catch (const rosbag::BagException& e) {
    *error = std::string("not a readable ROS 1 bag: ") + e.what();
  } catch (const std::exception& e) {
    *error = e.what();
  }
  return false;
}

}  // namespace

extern "C" const robohop::internal::RosbagApi* robohop_rosbag_api() {
  static const robohop::internal::RosbagApi api = [] {
    robohop::internal::RosbagApi a;
    a.read_images = &ReadImages;
    return a;
  }();
  return &api;
}
