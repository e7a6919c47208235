// Frames from a video file or a camera, through the OpenCV I/O plugin
// (librobohop_opencv_io.so, see plugin.h), loaded only when a video or a
// camera is opened.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace robohop {

class VideoSource {
 public:
  virtual ~VideoSource() = default;
  // The next frame (BGR 8-bit), or an empty Mat at the end.
  virtual cv::Mat Next() = 0;
};

// Open and read the first frame; throw robohop::Error naming `option` and
// the file or camera when it cannot be opened or yields no frame (a file
// that is not a video), or when the plugin is missing.
std::unique_ptr<VideoSource> OpenVideoFile(const std::string& path, const std::string& option = "--video");
std::unique_ptr<VideoSource> OpenCamera(int index, const std::string& option = "--camera");

}  // namespace robohop
