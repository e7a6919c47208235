// LoadFrameImage.
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/image_io.h"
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
    image = ReadImage(f.source_path);
  } catch (const Error&) {
    return gray;
  }
  if (image.size() != size) cv::resize(image, image, size, 0, 0, cv::INTER_AREA);
  return image;
}

}  // namespace robohop
