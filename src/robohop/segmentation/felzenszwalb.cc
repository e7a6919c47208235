// Felzenszwalb-Huttenlocher graph-based segmentation and its Segmenter.
//
// Components are 4-connected by construction (the graph joins each pixel to
// its 4 neighbours and merging only follows graph edges, also in the
// min_size and sliver passes), so labels are never split further. Every
// pixel gets a label; after dropping segments under min_area_fraction the
// remaining masks are disjoint but need not cover the image.
#include "robohop/segmentation/felzenszwalb.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "robohop/core/disjoint_sets.h"
#include "robohop/core/error.h"
#include "robohop/segmentation/label_segments.h"
#include "robohop/segmentation/segmenters_internal.h"

namespace robohop {
namespace {

// Merges sliver components (see FelzenszwalbParams::sliver_fraction) of a
// compact labeling with n labels in place; returns the new label count.
int MergeSlivers(int* labels, int h, int w, int n, const float* px, int ch, double fraction,
                 FelzenszwalbWorkspace& ws) {
  ws.area.assign(n, 0);
  ws.interior.assign(n, 0);
  ws.colour_sum.assign(static_cast<std::size_t>(n) * ch, 0.0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int p = y * w + x, l = labels[p];
      ++ws.area[l];
      for (int c = 0; c < ch; ++c) ws.colour_sum[static_cast<std::size_t>(l) * ch + c] += px[p * ch + c];
      const bool in = (x == 0 || labels[p - 1] == l) && (x + 1 == w || labels[p + 1] == l) &&
                      (y == 0 || labels[p - w] == l) && (y + 1 == h || labels[p + w] == l);
      ws.interior[l] += in;
    }
  }
  auto sliver = [&](int l) { return ws.interior[l] < fraction * ws.area[l]; };
  ws.neighbours.resize(n);
  for (auto& v : ws.neighbours) v.clear();
  auto link = [&](int a, int b) {
    if (a == b) return;
    if (sliver(a) && !sliver(b)) ws.neighbours[a].push_back(b);
    if (sliver(b) && !sliver(a)) ws.neighbours[b].push_back(a);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int p = y * w + x;
      if (x + 1 < w) link(labels[p], labels[p + 1]);
      if (y + 1 < h) link(labels[p], labels[p + w]);
    }
  ws.target.resize(n);
  auto mean = [&](int l, int c) {
    return ws.colour_sum[static_cast<std::size_t>(l) * ch + c] / ws.area[l];
  };
  for (int l = 0; l < n; ++l) {
    ws.target[l] = l;
    double best = std::numeric_limits<double>::infinity();
    for (int m : ws.neighbours[l]) {
      double d = 0;
      for (int c = 0; c < ch; ++c) d += (mean(l, c) - mean(m, c)) * (mean(l, c) - mean(m, c));
      if (d < best || (d == best && m < ws.target[l])) best = d, ws.target[l] = m;
    }
  }
  // Compact the surviving labels, keeping raster order of first appearance.
  ws.id.assign(n, -1);
  int next = 0;
  for (int p = 0; p < h * w; ++p) {
    const int t = ws.target[labels[p]];
    if (ws.id[t] < 0) ws.id[t] = next++;
    labels[p] = ws.id[t];
  }
  return next;
}

}  // namespace

cv::Mat FelzenszwalbLabels(const cv::Mat& image, const FelzenszwalbParams& params,
                           FelzenszwalbWorkspace* workspace) {
  Require(!image.empty() && image.depth() == CV_8U &&
              (image.channels() == 1 || image.channels() == 3),
          "FelzenszwalbLabels: image must be a non-empty 8-bit grey or BGR image");
  FelzenszwalbWorkspace local;
  FelzenszwalbWorkspace& ws = workspace ? *workspace : local;
  const int h = image.rows, w = image.cols, n = h * w, ch = image.channels();
  image.convertTo(ws.smooth, CV_32F);
  if (params.sigma > 0)
    cv::GaussianBlur(ws.smooth, ws.smooth, cv::Size(0, 0), params.sigma, params.sigma);
  if (!ws.smooth.isContinuous()) ws.smooth = ws.smooth.clone();
  const float* px = ws.smooth.ptr<float>(0);

  // 4-connected grid as in OpenCV: edges to the right and down neighbours.
  const int offset[2] = {1, w};
  ws.edges.resize(static_cast<std::size_t>(n) * 2);
  std::size_t m = 0;
  auto add = [&](int p, int dir) {
    const float* a = px + static_cast<std::size_t>(p) * ch;
    const float* b = px + static_cast<std::size_t>(p + offset[dir]) * ch;
    float s = 0.f;
    for (int c = 0; c < ch; ++c) s += (a[c] - b[c]) * (a[c] - b[c]);
    ws.edges[m++] = {static_cast<std::uint32_t>(p) << 2 | static_cast<std::uint32_t>(dir),
                     std::sqrt(s)};
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int p = y * w + x;
      if (x + 1 < w) add(p, 0);
      if (y + 1 < h) add(p, 1);
    }
  }
  // Exact stable sort by weight: LSD radix sort, two 16-bit passes over the
  // bit pattern of the (non-negative) float weights, which orders like the
  // floats themselves.
  ws.sorted.resize(m);
  ws.bucket_start.resize(1 << 16);
  auto bits = [](float wt) {
    std::uint32_t u;
    std::memcpy(&u, &wt, sizeof u);
    return u;
  };
  for (int pass = 0; pass < 2; ++pass) {
    const int shift = 16 * pass;
    auto& src = pass == 0 ? ws.edges : ws.sorted;
    auto& dst = pass == 0 ? ws.sorted : ws.edges;
    std::fill(ws.bucket_start.begin(), ws.bucket_start.end(), 0);
    for (std::size_t i = 0; i < m; ++i) ++ws.bucket_start[(bits(src[i].weight) >> shift) & 0xffff];
    int sum = 0;
    for (int& c : ws.bucket_start) {
      const int count = c;
      c = sum;
      sum += count;
    }
    for (std::size_t i = 0; i < m; ++i)
      dst[ws.bucket_start[(bits(src[i].weight) >> shift) & 0xffff]++] = src[i];
  }
  const auto& sorted = ws.edges;

  const float k = static_cast<float>(params.k);
  DisjointSets sets{ws.parent, ws.size};
  sets.Reset(static_cast<int>(n));
  ws.threshold.assign(n, k);
  auto ends = [&](const FelzenszwalbWorkspace::Edge& e, int& a, int& b) {
    const int p = static_cast<int>(e.from_dir >> 2);
    a = sets.Find(p);
    b = sets.Find(p + offset[e.from_dir & 1]);
  };
  for (std::size_t i = 0; i < m; ++i) {
    const auto& e = sorted[i];
    int a, b;
    ends(e, a, b);
    if (a == b) continue;
    if (e.weight <= ws.threshold[a] && e.weight <= ws.threshold[b]) {
      a = sets.Join(a, b);
      ws.threshold[a] = e.weight + k / static_cast<float>(ws.size[a]);
    }
  }
  for (std::size_t i = 0; i < m; ++i) {
    int a, b;
    ends(sorted[i], a, b);
    if (a != b && (ws.size[a] < params.min_size || ws.size[b] < params.min_size))
      sets.Join(a, b);
  }
  cv::Mat labels(h, w, CV_32SC1);
  int* out = labels.ptr<int>(0);
  ws.id.assign(n, -1);
  int next = 0;
  for (int p = 0; p < n; ++p) {
    const int r = sets.Find(p);
    if (ws.id[r] < 0) ws.id[r] = next++;
    out[p] = ws.id[r];
  }
  // Slivers next only to slivers are merged once their neighbours have been.
  for (int pass = 0; pass < 4 && params.sliver_fraction > 0; ++pass) {
    const int merged = MergeSlivers(out, h, w, next, px, ch, params.sliver_fraction, ws);
    if (merged == next) break;
    next = merged;
  }
  return labels;
}

namespace internal {
namespace {

class FelzenszwalbSegmenter : public Segmenter {
 public:
  explicit FelzenszwalbSegmenter(const SegmenterOptions& options)
      : options_(options),
        params_{options.felzenszwalb_k, options.felzenszwalb_sigma,
                options.felzenszwalb_min_size, options.felzenszwalb_sliver_fraction} {}

  std::vector<robohop::Segment> Segment(const cv::Mat& image_bgr,
                                        const std::string& image_path) override {
    Require(!image_bgr.empty(), "felzenszwalb: image '" + image_path + "' is empty");
    Require(image_bgr.depth() == CV_8U &&
                (image_bgr.channels() == 3 || image_bgr.channels() == 1),
            "felzenszwalb: image '" + image_path + "' must be 8-bit BGR or grey");
    std::vector<robohop::Segment> segments =
        SegmentsFromLabels(FelzenszwalbLabels(image_bgr, params_, &workspace_));
    DropSmallSegments(segments, image_bgr.rows, image_bgr.cols, options_.min_area_fraction);
    return segments;
  }

  std::string Name() const override { return "felzenszwalb"; }

 private:
  SegmenterOptions options_;
  FelzenszwalbParams params_;
  FelzenszwalbWorkspace workspace_;
};

}  // namespace

std::unique_ptr<Segmenter> MakeFelzenszwalbSegmenter(const SegmenterOptions& options) {
  return std::make_unique<FelzenszwalbSegmenter>(options);
}

}  // namespace internal
}  // namespace robohop
