// SAM automatic-mask-generation primitives (sam_amg.h).
#include "robohop/models/sam_amg.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"

namespace robohop::models::sam {

std::vector<Point2> BuildPointGrid(int n) {
  Require(n >= 1, "BuildPointGrid: points per side must be >= 1");
  const double offset = 1.0 / (2.0 * n);
  std::vector<double> side(n);
  // np.linspace(offset, 1 - offset, n)
  const double step = n > 1 ? (1.0 - 2.0 * offset) / (n - 1) : 0.0;
  for (int i = 0; i < n; ++i) side[i] = (n > 1 && i == n - 1) ? 1.0 - offset : offset + i * step;
  std::vector<Point2> points;
  points.reserve(static_cast<std::size_t>(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) points.push_back({side[x], side[y]});
  return points;
}

std::vector<std::vector<Point2>> BuildAllLayerPointGrids(int n_per_side, int n_layers,
                                                         int scale_per_layer) {
  std::vector<std::vector<Point2>> grids;
  for (int i = 0; i <= n_layers; ++i) {
    const int n = static_cast<int>(n_per_side / std::pow(static_cast<double>(scale_per_layer), i));
    grids.push_back(BuildPointGrid(std::max(n, 1)));
  }
  return grids;
}

CropBoxes GenerateCropBoxes(int im_h, int im_w, int n_layers, double overlap_ratio) {
  CropBoxes out;
  const int short_side = std::min(im_h, im_w);
  out.boxes.push_back({0, 0, im_w, im_h});
  out.layers.push_back(0);
  auto crop_len = [](int orig_len, int n_crops, int overlap) {
    return static_cast<int>(std::ceil((static_cast<double>(overlap) * (n_crops - 1) + orig_len) /
                                      n_crops));
  };
  for (int layer = 0; layer < n_layers; ++layer) {
    const int n_crops = 1 << (layer + 1);
    const int overlap = static_cast<int>(overlap_ratio * short_side * (2.0 / n_crops));
    const int crop_w = crop_len(im_w, n_crops, overlap);
    const int crop_h = crop_len(im_h, n_crops, overlap);
    // itertools.product(x0s, y0s): x outer, y inner.
    for (int i = 0; i < n_crops; ++i) {
      for (int j = 0; j < n_crops; ++j) {
        const int x0 = (crop_w - overlap) * i, y0 = (crop_h - overlap) * j;
        out.boxes.push_back({x0, y0, std::min(x0 + crop_w, im_w), std::min(y0 + crop_h, im_h)});
        out.layers.push_back(layer + 1);
      }
    }
  }
  return out;
}

std::array<int, 2> PreprocessShape(int h, int w, int long_side) {
  const double scale = long_side * 1.0 / std::max(h, w);
  const double nh = h * scale, nw = w * scale;
  return {static_cast<int>(nh + 0.5), static_cast<int>(nw + 0.5)};
}

Point2 ApplyCoords(Point2 p, int h, int w, int long_side) {
  const auto [nh, nw] = PreprocessShape(h, w, long_side);
  return {p.x * (static_cast<double>(nw) / w), p.y * (static_cast<double>(nh) / h)};
}

float StabilityScore(const float* logits, std::size_t n, float mask_threshold, float offset) {
  std::int64_t inter = 0, uni = 0;
  const float hi = mask_threshold + offset, lo = mask_threshold - offset;
  for (std::size_t i = 0; i < n; ++i) {
    inter += logits[i] > hi;
    uni += logits[i] > lo;
  }
  return uni > 0 ? static_cast<float>(static_cast<double>(inter) / uni) : 0.f;
}

BoxXyxy MaskBox(const cv::Mat& mask) {
  int x0 = mask.cols, y0 = mask.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (row[x]) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = y;
      }
    }
  }
  if (x1 < 0) return {0, 0, 0, 0};
  return {x0, y0, x1, y1};
}

std::vector<int> Nms(const std::vector<std::array<float, 4>>& boxes,
                     const std::vector<float>& scores, double iou_threshold) {
  Require(boxes.size() == scores.size(), "Nms: boxes and scores differ in length");
  std::vector<int> order(boxes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return scores[a] > scores[b]; });
  std::vector<char> suppressed(boxes.size(), 0);
  std::vector<int> keep;
  for (std::size_t oi = 0; oi < order.size(); ++oi) {
    const int i = order[oi];
    if (suppressed[i]) continue;
    keep.push_back(i);
    const auto& a = boxes[i];
    const float area_a = (a[2] - a[0]) * (a[3] - a[1]);
    for (std::size_t oj = oi + 1; oj < order.size(); ++oj) {
      const int j = order[oj];
      if (suppressed[j]) continue;
      const auto& b = boxes[j];
      const float w = std::max(0.f, std::min(a[2], b[2]) - std::max(a[0], b[0]));
      const float h = std::max(0.f, std::min(a[3], b[3]) - std::max(a[1], b[1]));
      const float inter = w * h;
      const float area_b = (b[2] - b[0]) * (b[3] - b[1]);
      const float iou = inter / (area_a + area_b - inter);
      if (iou > iou_threshold) suppressed[j] = 1;
    }
  }
  return keep;
}

std::vector<int> Nms(const std::vector<BoxXyxy>& boxes, const std::vector<float>& scores,
                     double iou_threshold) {
  std::vector<std::array<float, 4>> f(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i)
    f[i] = {static_cast<float>(boxes[i].x0), static_cast<float>(boxes[i].y0),
            static_cast<float>(boxes[i].x1), static_cast<float>(boxes[i].y1)};
  return Nms(f, scores, iou_threshold);
}

bool IsBoxNearCropEdge(const BoxXyxy& box, const BoxXyxy& crop, const BoxXyxy& image,
                       double atol) {
  const int b[4] = {box.x0 + crop.x0, box.y0 + crop.y0, box.x1 + crop.x0, box.y1 + crop.y0};
  const int c[4] = {crop.x0, crop.y0, crop.x1, crop.y1};
  const int m[4] = {image.x0, image.y0, image.x1, image.y1};
  for (int k = 0; k < 4; ++k) {
    const bool near_crop = std::abs(b[k] - c[k]) <= atol;
    const bool near_image = std::abs(b[k] - m[k]) <= atol;
    if (near_crop && !near_image) return true;
  }
  return false;
}

bool RemoveSmallRegions(cv::Mat& mask, int area_threshold, RegionMode mode) {
  const bool holes = mode == RegionMode::kHoles;
  cv::Mat binary = mask != 0;  // 0/255
  cv::Mat working;
  if (holes) cv::bitwise_not(binary, working); else working = binary;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(working, labels, stats, centroids, 8, CV_32S);
  std::vector<char> fill(n, 0);  // labels that end up inside the mask
  bool any_small = false;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) < area_threshold) any_small = true;
  if (!any_small) {
    mask = binary / 255;
    return false;
  }
  if (holes) {
    fill[0] = 1;
    for (int i = 1; i < n; ++i) fill[i] = stats.at<int>(i, cv::CC_STAT_AREA) < area_threshold;
  } else {
    bool any = false;
    for (int i = 1; i < n; ++i) {
      fill[i] = stats.at<int>(i, cv::CC_STAT_AREA) >= area_threshold;
      any = any || fill[i];
    }
    if (!any) {  // every island is small: keep the largest (first on ties)
      int best = 1;
      for (int i = 2; i < n; ++i)
        if (stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
      fill[best] = 1;
    }
  }
  cv::Mat out(mask.rows, mask.cols, CV_8U);
  for (int y = 0; y < mask.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) o[x] = fill[l[x]];
  }
  mask = out;
  return true;
}

RleMask EncodeRegion(const cv::Mat& region, int x0, int y0, int image_h, int image_w) {
  Require(region.type() == CV_8UC1 && x0 >= 0 && y0 >= 0 && x0 + region.cols <= image_w &&
              y0 + region.rows <= image_h,
          "EncodeRegion: region outside the image");
  RleMask rle;
  rle.height = image_h;
  rle.width = image_w;
  // Columns of the region as contiguous rows.
  cv::Mat columns;
  cv::transpose(region, columns);
  bool current = false;  // runs start with zeros
  std::uint64_t run = static_cast<std::uint64_t>(x0) * image_h;
  const std::uint64_t gap = static_cast<std::uint64_t>(image_h - region.rows);
  for (int x = 0; x < columns.rows; ++x) {
    const std::uint8_t* col = columns.ptr<std::uint8_t>(x);
    if (!current) {
      run += y0;
    } else if (y0 > 0) {
      rle.counts.push_back(static_cast<std::uint32_t>(run));
      run = y0;
      current = false;
    }
    for (int y = 0; y < columns.cols; ++y) {
      const bool on = col[y] != 0;
      if (on != current) {
        rle.counts.push_back(static_cast<std::uint32_t>(run));
        run = 0;
        current = on;
      }
      ++run;
    }
    const std::uint64_t after = gap - y0;
    if (after > 0) {
      if (current) {
        rle.counts.push_back(static_cast<std::uint32_t>(run));
        run = 0;
        current = false;
      }
      run += after;
    }
  }
  const std::uint64_t tail = static_cast<std::uint64_t>(image_w - x0 - region.cols) * image_h;
  if (tail > 0) {
    if (current) {
      rle.counts.push_back(static_cast<std::uint32_t>(run));
      run = 0;
      current = false;
    }
    run += tail;
  }
  rle.counts.push_back(static_cast<std::uint32_t>(run));
  return rle;
}

}  // namespace robohop::models::sam
