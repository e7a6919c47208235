#include "robohop/models/segment_inputs.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/core/rle.h"

namespace robohop::models {

Matrix PatchWeights(const std::vector<Segment>& segments, cv::Size image_size, int grid_h,
                    int grid_w) {
  Require(grid_h > 0 && grid_w > 0, "PatchWeights: empty patch grid");
  Matrix weights = Matrix::Zero(static_cast<Eigen::Index>(segments.size()), grid_h * grid_w);
  cv::Mat as_float, small;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const RleMask& rle = segments[s].mask;
    Require(rle.height == image_size.height && rle.width == image_size.width,
            "segment " + std::to_string(s) + ": mask is " + std::to_string(rle.width) + "x" +
                std::to_string(rle.height) + ", image is " + std::to_string(image_size.width) +
                "x" + std::to_string(image_size.height));
    DecodeMask(rle).convertTo(as_float, CV_32F, 1.0 / 255.0);
    cv::resize(as_float, small, cv::Size(grid_w, grid_h), 0, 0, cv::INTER_AREA);
    float total = 0;
    for (int y = 0; y < grid_h; ++y) {
      const float* row = small.ptr<float>(y);
      for (int x = 0; x < grid_w; ++x) {
        weights(static_cast<Eigen::Index>(s), y * grid_w + x) = row[x];
        total += row[x];
      }
    }
    if (total <= 0) {
      const int gx = std::clamp(static_cast<int>(segments[s].centroid_x * grid_w / image_size.width), 0, grid_w - 1);
      const int gy = std::clamp(static_cast<int>(segments[s].centroid_y * grid_h / image_size.height), 0, grid_h - 1);
      weights(static_cast<Eigen::Index>(s), gy * grid_w + gx) = 1;
    }
  }
  return weights;
}

Matrix PoolPatchFeatures(const Matrix& weights, const Matrix& features) {
  Require(weights.cols() == features.rows(),
          "PoolPatchFeatures: " + std::to_string(weights.cols()) + " grid cells in the weights, " +
              std::to_string(features.rows()) + " feature rows");
  Matrix pooled = weights * features;
  for (Eigen::Index r = 0; r < pooled.rows(); ++r) {
    const float w = weights.row(r).sum();
    if (w > 0) pooled.row(r) /= w;
  }
  NormalizeRows(pooled);
  return pooled;
}

cv::Mat SegmentCrop(const cv::Mat& image_bgr, const Segment& segment, const CropOptions& o) {
  Require(!image_bgr.empty() && image_bgr.type() == CV_8UC3, "SegmentCrop: expected a BGR 8-bit image");
  Require(segment.mask.height > 0 && segment.mask.width > 0, "SegmentCrop: empty mask");
  Require(o.size.width > 0 && o.size.height > 0, "SegmentCrop: empty output size");
  const bool same = segment.mask.height == image_bgr.rows && segment.mask.width == image_bgr.cols;
  const double sx = same ? 1.0 : static_cast<double>(image_bgr.cols) / segment.mask.width;
  const double sy = same ? 1.0 : static_cast<double>(image_bgr.rows) / segment.mask.height;
  const BoundingBox& b = segment.bbox;
  const double bw = b.width * sx, bh = b.height * sy;
  const double longer = std::max(1.0, std::max(bw, bh));
  const double side = longer * (1.0 + 2.0 * o.padding);
  const double cx = b.x * sx + bw / 2.0, cy = b.y * sy + bh / 2.0;
  const int x0 = static_cast<int>(std::floor(cx - side / 2)), y0 = static_cast<int>(std::floor(cy - side / 2));
  const int s = std::max(1, static_cast<int>(std::lround(side)));
  cv::Mat canvas(s, s, CV_8UC3, o.fill);
  const cv::Rect region = cv::Rect(x0, y0, s, s) & cv::Rect(0, 0, image_bgr.cols, image_bgr.rows);
  if (region.area() > 0) {
    cv::Mat mask = DecodeMask(segment.mask);
    if (!same) {
      cv::Mat scaled;
      cv::resize(mask, scaled, image_bgr.size(), 0, 0, cv::INTER_NEAREST);
      mask = scaled;
    }
    image_bgr(region).copyTo(canvas(cv::Rect(region.x - x0, region.y - y0, region.width, region.height)),
                             mask(region));
  }
  cv::Mat out;
  cv::resize(canvas, out, o.size, 0, 0, s > o.size.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

const cv::Mat& ModelSource(const cv::Mat& image, const cv::Mat& source, const std::string& what) {
  if (source.empty()) return image;
  Require(source.type() == CV_8UC3, what + ": the frame as it came is not an 8-bit BGR image");
  return source;
}

}  // namespace robohop::models
