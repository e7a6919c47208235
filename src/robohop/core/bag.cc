#include "robohop/core/bag.h"

#include <climits>
#include <cstdlib>
#include <cstdio>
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

BagImage Decode(const std::string& what, const std::string& topic, const internal::BagImageMessage& m) {
  const std::string where = what + " topic " + topic + " message " + std::to_string(m.index);
  BagImage b;
  b.index = m.index;
  b.stamp_s = m.header_stamp_s > 0 ? m.header_stamp_s : m.bag_time_s;
  b.bgr = m.compressed ? DecodeImage(m.data, where)
                       : RawImageToBgr(m.encoding, m.width, m.height, m.step, m.data.data(), m.data.size(), where);
  return b;
}

}  // namespace

std::vector<BagImage> ReadBagImages(const std::string& path, const std::string& topic, int every) {
  const std::string what = "--bag " + path;
  Require(every >= 1, "--every must be >= 1");
  RequireRegularFile(path, what);
  const internal::RosbagApi& api = Rosbag(what);
  std::vector<BagImage> images;
  std::string error;
  const bool ok = api.read_images(path, topic, every, [&](internal::BagImageMessage&& m) {
    images.push_back(Decode(what, topic, m));
  }, &error);
  Require(ok, what + ": " + error);
  Require(!images.empty(), what + ": topic " + topic + " has no images");
  return images;
}

std::string FormatBagSource(const BagSource& s) {
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%.6f", s.stamp_s);
  return s.bag + ":" + s.topic + "#" + std::to_string(s.index) + "@" + stamp;
}

bool ParseBagSource(const std::string& source_path, BagSource* out) {
  const std::size_t at = source_path.rfind('@');
  if (at == std::string::npos) return false;
  const std::size_t hash = source_path.rfind('#', at);
  if (hash == std::string::npos) return false;
  const std::size_t colon = source_path.rfind(':', hash);
  if (colon == std::string::npos || colon == 0 || colon + 1 >= hash || source_path[colon + 1] != '/') return false;
  const std::string index = source_path.substr(hash + 1, at - hash - 1);
  const std::string stamp = source_path.substr(at + 1);
  if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos || stamp.empty()) return false;
  char* end = nullptr;
  const double stamp_s = std::strtod(stamp.c_str(), &end);
  if (end == nullptr || *end != '\0') return false;
  BagSource s;
  s.bag = source_path.substr(0, colon);
  s.topic = source_path.substr(colon + 1, hash - colon - 1);
  s.index = static_cast<std::size_t>(std::strtoull(index.c_str(), nullptr, 10));
  s.stamp_s = stamp_s;
  *out = std::move(s);
  return true;
}

cv::Mat ReadBagImage(const std::string& path, const std::string& topic, std::size_t index) {
  const std::string what = "--bag " + path;
  RequireRegularFile(path, what);
  const internal::RosbagApi& api = Rosbag(what);
  Require(index <= static_cast<std::size_t>(INT_MAX), what + ": topic " + topic + " has no message " +
                                                          std::to_string(index));
  // Every `every`-th message is handed over: with every = index the wanted
  // one is the second, with every = INT_MAX message 0 is the only one.
  const int every = index == 0 ? INT_MAX : static_cast<int>(index);
  cv::Mat image;
  std::string error;
  const bool ok = api.read_images(path, topic, every, [&](internal::BagImageMessage&& m) {
    if (m.index == index) image = Decode(what, topic, m).bgr;
  }, &error);
  Require(ok, what + ": " + error);
  Require(!image.empty(), what + ": topic " + topic + " has no message " + std::to_string(index));
  return image;
}

}  // namespace robohop
