// LoadFrameImage and WritePng.
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/visualization/draw.h"
#include "robohop/visualization/draw_style.h"

namespace robohop {

cv::Mat LoadFrameImage(const TopologicalMap& map, FrameId frame) {
  const Frame& f = vis::CheckedFrame(map, frame, "LoadFrameImage");
  const cv::Size size(f.width, f.height);
  const cv::Mat gray(size, CV_8UC3, cv::Scalar::all(128));
  std::error_code ec;
  if (f.source_path.empty() || !std::filesystem::is_regular_file(f.source_path, ec)) return gray;
  cv::Mat image;
  try {
    image = cv::imread(f.source_path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    return gray;
  }
  if (image.empty()) return gray;
  if (image.size() != size) cv::resize(image, image, size, 0, 0, cv::INTER_AREA);
  return image;
}

void WritePng(const std::string& path, const cv::Mat& image) {
  Require(!path.empty(), "WritePng: empty file name");
  Require(!image.empty(), "WritePng: nothing to write to " + path + " (empty image)");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  Require(parent.empty() || std::filesystem::is_directory(parent, ec),
          "WritePng: cannot write " + path + ": directory " + parent.string() + " does not exist");
  std::vector<std::uint8_t> bytes;
  bool encoded = false;
  try {
    encoded = cv::imencode(".png", image, bytes);
  } catch (const cv::Exception& e) {
    throw Error("WritePng: cannot encode " + path + " as PNG: " + e.what());
  }
  Require(encoded, "WritePng: cannot encode " + path + " as PNG");
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  Require(out.good(), "WritePng: cannot open " + path + " for writing");
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  Require(out.good(), "WritePng: failed writing " + path);
}

}  // namespace robohop
