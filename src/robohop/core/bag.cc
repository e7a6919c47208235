#include "robohop/core/bag.h"

#include <filesystem>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/plugin.h"
#include "robohop/core/rosbag_plugin.h"

namespace robohop {

namespace {

const internal::RosbagApi& Rosbag(const std::string& purpose) {
  const PluginHandle& plugin = LoadPlugin("librobohop_rosbag.so", "ROBOHOP_ROSBAG_PLUGIN");
  using Entry = const internal::RosbagApi* (*)();
  const auto entry = reinterpret_cast<Entry>(PluginSymbol(plugin, "robohop_rosbag_api"));
  Require(plugin.library != nullptr,
          purpose + " needs robohop's ROS bag plugin, built when Debian's ROS 1 is installed "
                    "(scripts/install_deps.sh, then rebuild): " + plugin.error);
  Require(entry != nullptr, purpose + ": " + plugin.path + " is not robohop's ROS bag plugin");
  const internal::RosbagApi* api = entry();
  Require(api != nullptr && api->abi == internal::kRosbagAbi,
          purpose + ": " + plugin.path + " was built for another version of robohop (rebuild it)");
  return *api;
}

}  // namespace

std::vector<BagImage> ReadBagImages(const std::string& path, const std::string& topic, int every) {
  const std::string what = "--bag " + path;
  Require(every >= 1, "--every must be >= 1");
  std::error_code ec;
  Require(std::filesystem::is_regular_file(path, ec), what + ": no such file");
  const internal::RosbagApi& api = Rosbag(what);
  std::vector<BagImage> images;
  std::string error;
  const bool ok = api.read_images(path, topic, every, [&](internal::BagImageMessage&& m) {
    const std::string where = what + " topic " + topic + " message " + std::to_string(m.index);
    BagImage b;
    b.index = m.index;
    b.stamp_s = m.header_stamp_s > 0 ? m.header_stamp_s : m.bag_time_s;
    b.bgr = m.compressed ? DecodeImage(m.data, where)
                         : RawImageToBgr(m.encoding, m.width, m.height, m.step, m.data.data(), m.data.size(), where);
    images.push_back(std::move(b));
  }, &error);
  Require(ok, what + ": " + error);
  Require(!images.empty(), what + ": topic " + topic + " has no images");
  return images;
}

}  // namespace robohop
