// Bilinear tap tables and the thresholded region resample (sam_resize.h).
#include "robohop/models/sam_resize.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "robohop/core/error.h"

namespace robohop::models::sam {

std::vector<LinearTaps> LinearTable(int in, int out) {
  Require(in > 0 && out > 0, "LinearTable: sizes must be positive");
  std::vector<LinearTaps> table(out);
  const float scale = static_cast<float>(in) / static_cast<float>(out);
  for (int o = 0; o < out; ++o) {
    float src = scale * (static_cast<float>(o) + 0.5f) - 0.5f;
    if (src < 0.f) src = 0.f;
    const int i0 = std::min(static_cast<int>(src), in - 1);
    const int i1 = std::min(i0 + 1, in - 1);
    const float l1 = src - static_cast<float>(i0);
    LinearTaps& t = table[o];
    t.start = i0;
    if (i1 == i0) {
      t.count = 1;
      t.weight[0] = 1.f;
    } else {
      t.count = 2;
      t.weight[0] = 1.f - l1;
      t.weight[1] = l1;
    }
  }
  return table;
}

std::vector<LinearTaps> Truncate(std::vector<LinearTaps> table, int keep) {
  Require(keep > 0 && keep <= static_cast<int>(table.size()), "Truncate: bad length");
  table.resize(keep);
  return table;
}

std::vector<LinearTaps> Compose(const std::vector<LinearTaps>& outer,
                                const std::vector<LinearTaps>& inner) {
  std::vector<LinearTaps> out(outer.size());
  for (std::size_t o = 0; o < outer.size(); ++o) {
    std::map<int, float> acc;
    for (int k = 0; k < outer[o].count; ++k) {
      const LinearTaps& in = inner.at(outer[o].start + k);
      for (int j = 0; j < in.count; ++j) acc[in.start + j] += outer[o].weight[k] * in.weight[j];
    }
    const int start = acc.begin()->first;
    const int span = acc.rbegin()->first - start + 1;
    Require(span <= 4, "Compose: tap span over 4");
    LinearTaps& t = out[o];
    t.start = start;
    t.count = span;
    for (const auto& [index, weight] : acc) t.weight[index - start] = weight;
  }
  return out;
}

namespace {

// Output range [first, last] whose taps touch inputs [lo, hi]; empty when
// first > last. Tables are monotone in start.
std::pair<int, int> OutputRange(const std::vector<LinearTaps>& table, int lo, int hi) {
  int first = -1, last = -2;
  for (int o = 0; o < static_cast<int>(table.size()); ++o) {
    const LinearTaps& t = table[o];
    if (t.start <= hi && t.start + t.count - 1 >= lo) {
      if (first < 0) first = o;
      last = o;
    }
  }
  return {first, last};
}

int MaxInput(const std::vector<LinearTaps>& table) {
  int m = 0;
  for (const LinearTaps& t : table) m = std::max(m, t.start + t.count - 1);
  return m;
}

}  // namespace

ThresholdedMap ResampleThreshold(const float* map, int in_h, int in_w,
                                 const std::vector<LinearTaps>& ty,
                                 const std::vector<LinearTaps>& tx, float low, float mid,
                                 float high, std::vector<float>* scratch) {
  ThresholdedMap result;
  // Bounding box of inputs > low among the inputs the tables use.
  const int use_h = std::min(in_h, MaxInput(ty) + 1), use_w = std::min(in_w, MaxInput(tx) + 1);
  int bx0 = use_w, bx1 = -1, by0 = use_h, by1 = -1;
  for (int y = 0; y < use_h; ++y) {
    const float* row = map + static_cast<std::size_t>(y) * in_w;
    int first = -1, last = -1;
    for (int x = 0; x < use_w; ++x) {
      if (row[x] > low) {
        if (first < 0) first = x;
        last = x;
      }
    }
    if (first >= 0) {
      by0 = std::min(by0, y);
      by1 = y;
      bx0 = std::min(bx0, first);
      bx1 = std::max(bx1, last);
    }
  }
  if (by1 < 0) return result;
  const auto [oy0, oy1] = OutputRange(ty, by0, by1);
  const auto [ox0, ox1] = OutputRange(tx, bx0, bx1);
  if (oy0 < 0 || ox0 < 0) return result;
  const int rows = oy1 - oy0 + 1, cols = ox1 - ox0 + 1;
  // Input rows the y taps of the region read.
  const int iy0 = ty[oy0].start, iy1 = ty[oy1].start + ty[oy1].count - 1;
  const int irows = iy1 - iy0 + 1;
  scratch->resize(static_cast<std::size_t>(irows) * cols);
  float* tmp = scratch->data();
  for (int r = 0; r < irows; ++r) {
    const float* row = map + static_cast<std::size_t>(iy0 + r) * in_w;
    float* out = tmp + static_cast<std::size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) {
      const LinearTaps& t = tx[ox0 + c];
      const float* src = row + t.start;
      float v = t.weight[0] * src[0];
      for (int k = 1; k < t.count; ++k) v += t.weight[k] * src[k];
      out[c] = v;
    }
  }
  result.x0 = ox0;
  result.y0 = oy0;
  result.region = cv::Mat(rows, cols, CV_8U);
  std::int64_t n_high = 0, n_mid = 0, n_low = 0;
  for (int r = 0; r < rows; ++r) {
    const LinearTaps& t = ty[oy0 + r];
    const float* s0 = tmp + static_cast<std::size_t>(t.start - iy0) * cols;
    std::uint8_t* out = result.region.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) {
      float v = t.weight[0] * s0[c];
      for (int k = 1; k < t.count; ++k) v += t.weight[k] * s0[static_cast<std::size_t>(k) * cols + c];
      n_high += v > high;
      n_low += v > low;
      const bool on = v > mid;
      n_mid += on;
      out[c] = on;
    }
  }
  result.count_high = n_high;
  result.count_mid = n_mid;
  result.count_low = n_low;
  return result;
}

}  // namespace robohop::models::sam
