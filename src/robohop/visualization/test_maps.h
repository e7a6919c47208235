// Test-only helpers: small topological maps built by hand from masks.
#pragma once

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "robohop/core/map.h"

namespace robohop::testing {

// Appends a frame of `size` (source_path empty: a generated frame).
inline FrameId AddFrame(TopologicalMap& map, cv::Size size) {
  const FrameId id(static_cast<std::uint32_t>(map.frames.size()));
  map.frames.push_back({id, "", size.width, size.height});
  return id;
}

// Appends a node for `mask` (CV_8U, non-zero inside) to the last frame.
inline NodeId AddSegment(TopologicalMap& map, const cv::Mat& mask) {
  const FrameId frame(static_cast<std::uint32_t>(map.frames.size() - 1));
  const NodeId id(static_cast<std::uint32_t>(map.nodes.size()));
  std::uint32_t index = 0;
  for (const Node& n : map.nodes) index += n.frame == frame;
  Segment s = MakeSegment(EncodeMask(mask));
  map.nodes.push_back({id, frame, index, s.centroid_x, s.centroid_y});
  map.segments.push_back(std::move(s));
  return id;
}

inline NodeId AddRect(TopologicalMap& map, cv::Rect rect) {
  const Frame& f = map.frames.back();
  cv::Mat mask = cv::Mat::zeros(f.height, f.width, CV_8U);
  mask(rect & cv::Rect(0, 0, f.width, f.height)).setTo(255);
  return AddSegment(map, mask);
}

inline NodeId AddDisc(TopologicalMap& map, cv::Point centre, int radius) {
  const Frame& f = map.frames.back();
  cv::Mat mask = cv::Mat::zeros(f.height, f.width, CV_8U);
  cv::circle(mask, centre, radius, cv::Scalar(255), cv::FILLED);
  return AddSegment(map, mask);
}

// Gives every node a unit descriptor so that the map validates.
inline void FinishMap(TopologicalMap& map) {
  map.descriptors = Matrix::Zero(static_cast<Eigen::Index>(map.nodes.size()), 4);
  map.descriptors.col(0).setOnes();
  map.descriptor_name = "test";
  map.Validate();
}

// A textured BGR test image (smooth gradients, deterministic).
inline cv::Mat GradientImage(cv::Size size) {
  cv::Mat im(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      im.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>(40 + 150 * x / size.width),
                                         static_cast<std::uint8_t>(60 + 120 * y / size.height), 90);
  return im;
}

}  // namespace robohop::testing
