// LoadFrameImage.
#include <algorithm>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "robohop/core/bag.h"
#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
#include "robohop/visualization/draw.h"
#include "robohop/visualization/draw_style.h"

namespace robohop {
namespace {

// The mid-gray stand-in, with why in it (wrapped lines, when it fits).
cv::Mat GapImage(cv::Size size, const std::string& why) {
  cv::Mat gray(size, CV_8UC3, cv::Scalar::all(128));
  if (why.empty() || size.width < 120 || size.height < 40) return gray;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double scale = std::clamp(size.width / 900.0, 0.35, 1.0);
  const int chars = std::max(8, static_cast<int>(size.width / (19 * scale)));
  const std::string text = "no image: " + why;
  int y = static_cast<int>(24 * scale) + 4;
  for (std::size_t i = 0; i < text.size() && y < size.height; i += static_cast<std::size_t>(chars)) {
    cv::putText(gray, text.substr(i, static_cast<std::size_t>(chars)), {4, y}, font, scale,
                cv::Scalar::all(255), 1, cv::LINE_AA);
    y += static_cast<int>(30 * scale) + 2;
  }
  return gray;
}

}  // namespace

cv::Mat LoadFrameImage(const TopologicalMap& map, FrameId frame, std::string* gap) {
  const Frame& f = vis::CheckedFrame(map, frame, "LoadFrameImage");
  const cv::Size size(f.width, f.height);
  std::string why;
  cv::Mat image;
  BagSource bag;
  // One stat of the source path (none when it cannot be read: "does not exist").
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_type type = f.source_path.empty() ? fs::file_type::none : fs::status(f.source_path, ec).type();
  const bool exists = type != fs::file_type::none && type != fs::file_type::not_found;
  if (f.source_path.empty()) {
    why = "frame " + std::to_string(frame.value) + " has no source image (generated)";
  } else if (!exists && ParseBagSource(f.source_path, &bag)) {
    try {
      image = ReadBagImage(bag.bag, bag.topic, bag.index);
    } catch (const Error& e) {
      why = e.what();
    }
  } else if (type != fs::file_type::regular) {
    why = "'" + f.source_path + "' " + (exists ? "is not a file" : "does not exist");
  } else {
    try {
      image = ReadImage(f.source_path);
    } catch (const Error& e) {
      why = e.what();
    }
  }
  if (gap != nullptr) *gap = why;
  if (image.empty()) return GapImage(size, f.source_path.empty() ? std::string() : why);
  if (image.size() != size) cv::resize(image, image, size, 0, 0, cv::INTER_AREA);
  return image;
}

}  // namespace robohop
