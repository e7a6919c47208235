#include "robohop/core/image_io.h"

#include <algorithm>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "robohop/core/error.h"

namespace robohop {
namespace fs = std::filesystem;

bool HasImageExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  for (const char* e : {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp", ".ppm", ".pgm"})
    if (ext == e) return true;
  return false;
}

std::vector<std::string> ListImages(const std::vector<std::string>& inputs) {
  Require(!inputs.empty(), "no input images given");
  std::vector<std::string> out;
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      std::vector<std::string> files;
      for (const auto& entry : fs::directory_iterator(input, ec))
        if (entry.is_regular_file() && HasImageExtension(entry.path().string()))
          files.push_back(entry.path().string());
      Require(!ec, input + ": cannot list directory: " + ec.message());
      Require(!files.empty(), input + ": directory contains no image files");
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else {
      Require(fs::exists(input, ec), input + ": no such file or directory");
      out.push_back(input);
    }
  }
  return out;
}

cv::Mat ReadImage(const std::string& path) {
  std::error_code ec;
  Require(fs::is_regular_file(path, ec), path + ": not a readable file");
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  Require(!image.empty(), path + ": cannot decode as an image");
  return image;
}

}  // namespace robohop
