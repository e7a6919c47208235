#include "robohop/segmentation/label_segments.h"

#include <algorithm>
#include <cstdint>

#include "robohop/core/error.h"

namespace robohop {

std::vector<Segment> SegmentsFromLabels(const cv::Mat& labels) {
  Require(labels.type() == CV_32SC1 && !labels.empty(),
          "SegmentsFromLabels: labels must be a non-empty CV_32SC1 image");
  const int h = labels.rows, w = labels.cols;
  int max_label = -1;
  for (int y = 0; y < h; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < w; ++x) max_label = std::max(max_label, row[x]);
  }
  const int n = max_label + 1;
  // Per label: its runs so far and the pixel index just after its last
  // foreground pixel (column-major order).
  std::vector<std::vector<std::uint32_t>> counts(n);
  std::vector<std::int64_t> end(n, 0);
  std::vector<char> seen(n, 0);
  const std::size_t step = labels.step1();
  const int* data = labels.ptr<int>(0);
  std::int64_t p = 0;
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y, ++p) {
      const int l = data[static_cast<std::size_t>(y) * step + x];
      if (l < 0) continue;
      if (seen[l] && end[l] == p) {
        ++counts[l].back();
      } else {
        counts[l].push_back(static_cast<std::uint32_t>(p - end[l]));  // zeros
        counts[l].push_back(1);
        seen[l] = 1;
      }
      end[l] = p + 1;
    }
  }
  const std::int64_t total = static_cast<std::int64_t>(h) * w;
  std::vector<Segment> out;
  for (int l = 0; l < n; ++l) {
    if (!seen[l]) continue;
    if (end[l] < total) counts[l].push_back(static_cast<std::uint32_t>(total - end[l]));
    RleMask rle;
    rle.height = h;
    rle.width = w;
    rle.counts = std::move(counts[l]);
    out.push_back(MakeSegment(std::move(rle)));
  }
  return out;
}

cv::Mat LabelsFromSegments(const std::vector<Segment>& segments, int height, int width) {
  Require(height > 0 && width > 0, "LabelsFromSegments: size must be positive");
  cv::Mat labels(height, width, CV_32SC1, cv::Scalar(-1));
  int* data = labels.ptr<int>(0);
  const std::int64_t total = static_cast<std::int64_t>(height) * width;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const RleMask& m = segments[i].mask;
    Require(m.height == height && m.width == width,
            "LabelsFromSegments: segment " + std::to_string(i) + " mask is " +
                std::to_string(m.height) + "x" + std::to_string(m.width) + ", image is " +
                std::to_string(height) + "x" + std::to_string(width));
    std::int64_t pos = 0;
    bool on = false;
    for (std::uint32_t run : m.counts) {
      if (on) {
        const std::int64_t stop = std::min<std::int64_t>(pos + run, total);
        for (std::int64_t q = pos; q < stop; ++q) {
          data[(q % height) * width + q / height] = static_cast<int>(i);
        }
      }
      pos += run;
      on = !on;
    }
  }
  return labels;
}

}  // namespace robohop
