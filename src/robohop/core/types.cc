#include "robohop/core/types.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "robohop/core/error.h"

namespace robohop {

Segment MakeSegment(RleMask mask) {
  Segment s;
  const int h = mask.height;
  std::int64_t area = 0;
  double sum_x = 0, sum_y = 0;
  int min_x = std::numeric_limits<int>::max(), min_y = min_x, max_x = -1, max_y = -1;
  std::int64_t pos = 0;
  bool on = false;
  for (std::uint32_t run : mask.counts) {
    if (on && run > 0) {
      // A run may span several columns; walk it column by column.
      std::int64_t p = pos, end = pos + run;
      while (p < end) {
        const int x = static_cast<int>(p / h);
        const int y0 = static_cast<int>(p % h);
        const std::int64_t col_end = std::min<std::int64_t>(end, static_cast<std::int64_t>(x + 1) * h);
        const int y1 = static_cast<int>(col_end - static_cast<std::int64_t>(x) * h);  // exclusive
        const int n = y1 - y0;
        area += n;
        sum_x += static_cast<double>(x) * n;
        sum_y += (static_cast<double>(y0) + y1 - 1) * n / 2.0;
        min_x = std::min(min_x, x);
        max_x = std::max(max_x, x);
        min_y = std::min(min_y, y0);
        max_y = std::max(max_y, y1 - 1);
        p = col_end;
      }
    }
    pos += run;
    on = !on;
  }
  s.area = area;
  if (area > 0) {
    s.centroid_x = static_cast<float>(sum_x / area);
    s.centroid_y = static_cast<float>(sum_y / area);
    s.bbox = {min_x, min_y, max_x - min_x + 1, max_y - min_y + 1};
  }
  s.mask = std::move(mask);
  return s;
}

const char* EdgeTypeName(EdgeType type) {
  switch (type) {
    case EdgeType::kIntra: return "intra";
    case EdgeType::kInter: return "inter";
    case EdgeType::kCrossSession: return "cross-session";
  }
  return "unknown";
}

Edge MakeEdge(NodeId a, NodeId b, EdgeType type, float similarity, std::uint32_t inliers) {
  if (b < a) std::swap(a, b);
  return Edge{a, b, type, similarity, inliers};
}

void FrameKeypoints::Validate(int width, int height, std::size_t segments, const std::string& what) const {
  const std::size_t n = x.size();
  if (y.size() != n || segment.size() != n)
    throw Error(what + ": keypoint arrays differ in length (" + std::to_string(n) + " x, " +
                std::to_string(y.size()) + " y, " + std::to_string(segment.size()) + " segment indices)");
  if (n == 0) {
    if (!descriptors.empty()) throw Error(what + ": descriptors without keypoints");
    return;
  }
  if (descriptor_bytes != 32 && descriptor_bytes != 64 && descriptor_bytes != 128)
    throw Error(what + ": keypoint descriptors of " + std::to_string(descriptor_bytes) +
                " bytes (expected 32, 64 or 128)");
  if (descriptors.size() != n * static_cast<std::size_t>(descriptor_bytes))
    throw Error(what + ": " + std::to_string(descriptors.size()) + " descriptor bytes for " + std::to_string(n) +
                " keypoints of " + std::to_string(descriptor_bytes) + " bytes");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::isfinite(x[i]) && std::isfinite(y[i]) && x[i] >= 0 && y[i] >= 0 && x[i] <= width &&
          y[i] <= height))
      throw Error(what + ": keypoint " + std::to_string(i) + " lies outside the " + std::to_string(width) + "x" +
                  std::to_string(height) + " frame");
    if (segment[i] < -1 || (segment[i] >= 0 && static_cast<std::size_t>(segment[i]) >= segments))
      throw Error(what + ": keypoint " + std::to_string(i) + " names segment " + std::to_string(segment[i]) +
                  " of " + std::to_string(segments));
  }
}

}  // namespace robohop
