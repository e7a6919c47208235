// Test helpers for the navigation tests: one-hot descriptors of kDim
// classes, segments by centroid and area in a kImage frame, observations
// from (segment, class) pairs.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "robohop/core/matrix.h"
#include "robohop/core/types.h"
#include "robohop/navigation/observation.h"

namespace robohop::navigation::testing {

inline constexpr int kDim = 8;
inline const cv::Size kImage(100, 80);

// A segment centred at (cx, 40) with a 10 x 10 box.
inline Segment Seg(float cx, std::int64_t area) {
  Segment s;
  s.centroid_x = cx;
  s.centroid_y = 40;
  s.area = area;
  s.bbox = BoundingBox{static_cast<int>(cx) - 5, 35, 10, 10};
  return s;
}

inline Matrix OneHot(const std::vector<int>& ids) {
  Matrix m = Matrix::Zero(static_cast<Eigen::Index>(ids.size()), kDim);
  for (std::size_t i = 0; i < ids.size(); ++i) m(static_cast<Eigen::Index>(i), ids[i]) = 1.f;
  return m;
}

inline Observation Obs(const std::vector<std::pair<Segment, int>>& segs) {
  Observation o;
  o.image_size = kImage;
  std::vector<int> ids;
  for (const auto& [s, id] : segs) {
    o.segments.push_back(s);
    ids.push_back(id);
  }
  o.descriptors = OneHot(ids);
  return o;
}

}  // namespace robohop::navigation::testing
