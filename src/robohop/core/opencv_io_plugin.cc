// librobohop_opencv_io.so: OpenCV's videoio and imgcodecs behind
// OpenCvIoApi (only this file includes their headers).
#include <exception>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "robohop/core/opencv_io_plugin.h"

namespace {

cv::Mat Decode(const std::vector<std::uint8_t>& bytes, int flags, std::string* error) {
  try {
    cv::Mat m = cv::imdecode(bytes, flags);
    if (m.empty()) *error = "not an image OpenCV can decode";
    return m;
  } catch (const std::exception& e) {
    *error = e.what();
    return {};
  }
}

// A capture opened by `open` (a file or a camera), or null with *error.
template <typename OpenFn>
void* Open(OpenFn&& open, std::string* error, const char* what) {
  try {
    auto capture = std::make_unique<cv::VideoCapture>();
    if (!open(*capture) || !capture->isOpened()) {
      *error = what;
      return nullptr;
    }
    return capture.release();
  } catch (const std::exception& e) {
    *error = e.what();
    return nullptr;
  }
}

void* OpenFile(const std::string& path, std::string* error) {
  return Open([&](cv::VideoCapture& c) { return c.open(path); }, error, "OpenCV cannot open it as a video");
}

void* OpenCamera(int index, std::string* error) {
  return Open([&](cv::VideoCapture& c) { return c.open(index); }, error, "OpenCV cannot open this camera");
}

bool Read(void* capture, cv::Mat* frame) {
  try {
    return static_cast<cv::VideoCapture*>(capture)->read(*frame) && !frame->empty();
  } catch (const std::exception&) {
    return false;
  }
}

void Close(void* capture) { delete static_cast<cv::VideoCapture*>(capture); }

}  // namespace

extern "C" const robohop::internal::OpenCvIoApi* robohop_opencv_io_api() {
  static const robohop::internal::OpenCvIoApi api{robohop::internal::kOpenCvIoAbi, &Decode, &OpenFile, &OpenCamera,
                                                  &Read, &Close};
  return &api;
}
