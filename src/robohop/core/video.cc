#include "robohop/core/video.h"

#include <filesystem>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/core/opencv_io_plugin.h"
#include "robohop/core/plugin.h"

namespace robohop {

namespace internal {

const OpenCvIoApi& OpenCvIo(const std::string& purpose) {
  const PluginHandle& plugin = LoadPlugin("librobohop_opencv_io.so", "ROBOHOP_OPENCV_IO_PLUGIN");
  using Entry = const OpenCvIoApi* (*)();
  const auto entry = reinterpret_cast<Entry>(PluginSymbol(plugin, "robohop_opencv_io_api"));
  Require(plugin.library != nullptr, purpose + " needs robohop's OpenCV I/O plugin: " + plugin.error);
  Require(entry != nullptr, purpose + ": " + plugin.path + " is not robohop's OpenCV I/O plugin");
  const OpenCvIoApi* api = entry();
  Require(api != nullptr && api->abi == kOpenCvIoAbi,
          purpose + ": " + plugin.path + " was built for another version of robohop (rebuild it)");
  return *api;
}

}  // namespace internal

namespace {

class CaptureSource : public VideoSource {
 public:
  CaptureSource(const internal::OpenCvIoApi& api, void* capture, const std::string& what)
      : api_(api), capture_(capture) {
    Require(api_.read(capture_, &first_), what + ": no frame could be read (not a video?)");
  }
  ~CaptureSource() override { api_.close(capture_); }
  cv::Mat Next() override {
    if (!first_.empty()) return std::move(first_);
    cv::Mat frame;
    if (!api_.read(capture_, &frame)) return {};
    return frame;
  }

 private:
  const internal::OpenCvIoApi& api_;
  void* capture_;
  cv::Mat first_;
};

}  // namespace

std::unique_ptr<VideoSource> OpenVideoFile(const std::string& path, const std::string& option) {
  RequireRegularFile(path, option + " " + path);
  const internal::OpenCvIoApi& api = internal::OpenCvIo(option + " " + path);
  std::string error;
  void* capture = api.open_file(path, &error);
  Require(capture != nullptr, option + " " + path + ": " + error);
  return std::make_unique<CaptureSource>(api, capture, option + " " + path);
}

std::unique_ptr<VideoSource> OpenCamera(int index, const std::string& option) {
  Require(index >= 0, option + " " + std::to_string(index) + ": a camera index is >= 0");
  const std::string what = option + " " + std::to_string(index);
  const internal::OpenCvIoApi& api = internal::OpenCvIo(what);
  std::string error;
  void* capture = api.open_camera(index, &error);
  Require(capture != nullptr, what + ": " + error);
  return std::make_unique<CaptureSource>(api, capture, what);
}

}  // namespace robohop
