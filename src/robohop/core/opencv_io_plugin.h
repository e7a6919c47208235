// Internal: the table of entry points of librobohop_opencv_io.so, the
// plugin that wraps OpenCV's videoio (files, cameras) and imgcodecs (the
// image formats image_io.cc does not decode itself). Built with robohop; the
// ABI is robohop's own C++ (same compiler, same OpenCV).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robohop::internal {

inline constexpr int kOpenCvIoAbi = 1;

struct OpenCvIoApi {
  int abi = kOpenCvIoAbi;
  // cv::imdecode(bytes, flags); empty with *error set on failure.
  cv::Mat (*decode)(const std::vector<std::uint8_t>& bytes, int flags, std::string* error) = nullptr;
  // A cv::VideoCapture opened on a file or a camera index; null with *error.
  void* (*open_file)(const std::string& path, std::string* error) = nullptr;
  void* (*open_camera)(int index, std::string* error) = nullptr;
  // The next frame (BGR); false at the end.
  bool (*read)(void* capture, cv::Mat* frame) = nullptr;
  void (*close)(void* capture) = nullptr;
};

// Loads the plugin; throws robohop::Error saying what `purpose` needs it
// for and where it was looked for.
const OpenCvIoApi& OpenCvIo(const std::string& purpose);

}  // namespace robohop::internal

extern "C" const robohop::internal::OpenCvIoApi* robohop_opencv_io_api();
