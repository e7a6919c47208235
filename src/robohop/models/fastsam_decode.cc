// YOLOv8-seg decoding as ultralytics does it (fastsam_decode.h).
#include "robohop/models/fastsam_decode.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/models/sam_amg.h"
#include "robohop/models/sam_resize.h"

namespace robohop::models::fastsam {

Letterbox ComputeLetterbox(int h, int w, int size) {
  Require(h > 0 && w > 0 && size > 0, "FastSAM: empty image");
  Letterbox lb;
  lb.size = size;
  lb.gain = std::min(static_cast<double>(size) / h, static_cast<double>(size) / w);
  // Python's round(): half to even, as std::nearbyint in the default mode.
  lb.new_w = static_cast<int>(std::nearbyint(w * lb.gain));
  lb.new_h = static_cast<int>(std::nearbyint(h * lb.gain));
  const double dw = (size - lb.new_w) / 2.0, dh = (size - lb.new_h) / 2.0;
  lb.left = static_cast<int>(std::nearbyint(dw - 0.1));
  lb.top = static_cast<int>(std::nearbyint(dh - 0.1));
  return lb;
}

cv::Mat ApplyLetterbox(const cv::Mat& bgr, const Letterbox& lb) {
  cv::Mat resized = bgr;
  if (bgr.cols != lb.new_w || bgr.rows != lb.new_h)
    cv::resize(bgr, resized, cv::Size(lb.new_w, lb.new_h), 0, 0, cv::INTER_LINEAR);
  cv::Mat out;
  cv::copyMakeBorder(resized, out, lb.top, lb.size - lb.new_h - lb.top, lb.left,
                     lb.size - lb.new_w - lb.left, cv::BORDER_CONSTANT,
                     cv::Scalar(114, 114, 114));
  return out;
}

std::vector<Detection> DecodePredictions(const float* preds, int channels, int n,
                                         int num_classes, double confidence, double iou,
                                         int max_det) {
  Require(num_classes >= 1 && channels > 4 + num_classes,
          "FastSAM: predictions have " + std::to_string(channels) + " channels, need > 4 + " +
              std::to_string(num_classes));
  const int nm = channels - 4 - num_classes;
  auto at = [&](int c, int i) { return preds[static_cast<std::size_t>(c) * n + i]; };
  std::vector<Detection> cands;
  for (int i = 0; i < n; ++i) {
    int best = 0;
    float score = at(4, i);
    for (int c = 1; c < num_classes; ++c)
      if (at(4 + c, i) > score) {
        score = at(4 + c, i);
        best = c;
      }
    if (!(score > confidence)) continue;
    Detection d;
    const float cx = at(0, i), cy = at(1, i), bw = at(2, i) / 2, bh = at(3, i) / 2;
    d.box = {cx - bw, cy - bh, cx + bw, cy + bh};
    d.score = score;
    d.cls = best;
    d.coeffs.resize(nm);
    for (int k = 0; k < nm; ++k) d.coeffs[k] = at(4 + num_classes + k, i);
    cands.push_back(std::move(d));
  }
  constexpr std::size_t kMaxNms = 30000;
  if (cands.size() > kMaxNms) {
    std::stable_sort(cands.begin(), cands.end(),
                     [](const Detection& a, const Detection& b) { return a.score > b.score; });
    cands.resize(kMaxNms);
  }
  constexpr float kMaxWh = 7680.f;  // class offset of ultralytics' batched NMS
  std::vector<std::array<float, 4>> boxes;
  std::vector<float> scores;
  for (const Detection& d : cands) {
    const float off = d.cls * kMaxWh;
    boxes.push_back({d.box[0] + off, d.box[1] + off, d.box[2] + off, d.box[3] + off});
    scores.push_back(d.score);
  }
  std::vector<int> keep = sam::Nms(boxes, scores, iou);
  if (static_cast<int>(keep.size()) > max_det) keep.resize(max_det);
  std::vector<Detection> out;
  for (int i : keep) out.push_back(std::move(cands[i]));
  return out;
}

namespace {

// Bilinear taps from the prototype grid (mh x mw) up to the network input.
struct ProtoTables {
  std::vector<sam::LinearTaps> y, x;
  ProtoTables(int mh, int mw, int input_h, int input_w)
      : y(sam::LinearTable(mh, input_h)), x(sam::LinearTable(mw, input_w)) {}
};

// sigmoid(coeffs @ protos) inside the box (crop_mask), upsampled to the
// input (`up`, built once per frame) and thresholded; the region around
// the mask (sam_resize.h).
sam::ThresholdedMap MaskRegion(const float* protos, int nm, int mh, int mw, const Detection& det,
                               int input_h, int input_w, const ProtoTables& up, std::vector<float>& low,
                               std::vector<float>& scratch) {
  Require(static_cast<int>(det.coeffs.size()) == nm, "FastSAM: mask coefficients != prototypes");
  // crop_mask at proto resolution: keep columns r with x1 <= r < x2.
  const float sx = static_cast<float>(mw) / input_w, sy = static_cast<float>(mh) / input_h;
  const float x1 = det.box[0] * sx, x2 = det.box[2] * sx, y1 = det.box[1] * sy,
              y2 = det.box[3] * sy;
  const std::size_t plane = static_cast<std::size_t>(mh) * mw;
  low.assign(plane, 0.f);
  for (int y = 0; y < mh; ++y) {
    if (!(y >= y1 && y < y2)) continue;
    for (int x = 0; x < mw; ++x) {
      if (!(x >= x1 && x < x2)) continue;
      const std::size_t p = static_cast<std::size_t>(y) * mw + x;
      float v = 0;
      for (int k = 0; k < nm; ++k) v += det.coeffs[k] * protos[k * plane + p];
      low[p] = 1.f / (1.f + std::exp(-v));
    }
  }
  return sam::ResampleThreshold(low.data(), mh, mw, up.y, up.x, 0.5f, 0.5f, 0.5f, &scratch);
}

// Outputs [first, last] of `table` whose taps all lie in [lo, hi], with
// taps rebased to lo.
std::vector<sam::LinearTaps> SubTable(const std::vector<sam::LinearTaps>& table, int lo, int hi,
                                      int* first) {
  std::vector<sam::LinearTaps> out;
  *first = -1;
  for (int o = 0; o < static_cast<int>(table.size()); ++o) {
    const sam::LinearTaps& t = table[o];
    if (t.start < lo || t.start + t.count - 1 > hi) {
      if (*first >= 0) break;
      continue;
    }
    if (*first < 0) *first = o;
    sam::LinearTaps r = t;
    r.start -= lo;
    out.push_back(r);
  }
  return out;
}

}  // namespace

cv::Mat ProcessMask(const float* protos, int nm, int mh, int mw, const Detection& det,
                    int input_h, int input_w) {
  std::vector<float> low, scratch;
  const sam::ThresholdedMap r =
      MaskRegion(protos, nm, mh, mw, det, input_h, input_w, ProtoTables(mh, mw, input_h, input_w), low, scratch);
  cv::Mat mask(input_h, input_w, CV_8U, cv::Scalar(0));
  if (!r.region.empty()) r.region.copyTo(mask(cv::Rect(r.x0, r.y0, r.region.cols, r.region.rows)));
  return mask;
}

cv::Mat UndoLetterbox(const cv::Mat& mask, const Letterbox& lb, int image_h, int image_w) {
  cv::Mat inner = mask(cv::Rect(lb.left, lb.top, lb.new_w, lb.new_h));
  cv::Mat f;
  inner.convertTo(f, CV_32F);
  cv::Mat resized;
  cv::resize(f, resized, cv::Size(image_w, image_h), 0, 0, cv::INTER_LINEAR);
  cv::Mat out = resized > 0.5f;  // 0/255
  return out / 255;
}

std::vector<Segment> DecodeSegments(const float* preds, int channels, int n, const float* protos,
                                    int nm, int mh, int mw, const Letterbox& lb, int image_h,
                                    int image_w, const FastSamOptions& options) {
  Require(channels == 4 + 1 + nm, "FastSAM: predictions have " + std::to_string(channels) +
                                      " channels, expected 4 + 1 + " + std::to_string(nm));
  const std::vector<Detection> dets =
      DecodePredictions(preds, channels, n, 1, options.confidence, options.iou,
                        options.max_detections);
  // UndoLetterbox per detection, computed only around the mask: the
  // unpadded letterbox mask (0/1, zero outside the mask region) resized
  // bilinearly to the image and thresholded at 0.5. The window keeps a
  // 2-px zero margin, so every output whose taps reach the mask has all its
  // taps inside the window.
  const auto ty = sam::LinearTable(lb.new_h, image_h), tx = sam::LinearTable(lb.new_w, image_w);
  const ProtoTables up(mh, mw, lb.size, lb.size);
  std::vector<float> low, scratch, window;
  std::vector<Segment> out;
  for (const Detection& d : dets) {
    const sam::ThresholdedMap m = MaskRegion(protos, nm, mh, mw, d, lb.size, lb.size, up, low, scratch);
    if (m.region.empty()) continue;
    // Mask region in unpadded coordinates, clipped, plus the margin.
    const int mx0 = std::max(m.x0 - lb.left, 0), my0 = std::max(m.y0 - lb.top, 0);
    const int mx1 = std::min(m.x0 + m.region.cols - lb.left, lb.new_w);
    const int my1 = std::min(m.y0 + m.region.rows - lb.top, lb.new_h);
    if (mx0 >= mx1 || my0 >= my1) continue;
    const int wx0 = std::max(mx0 - 2, 0), wy0 = std::max(my0 - 2, 0);
    const int wx1 = std::min(mx1 + 2, lb.new_w), wy1 = std::min(my1 + 2, lb.new_h);
    const int ww = wx1 - wx0, wh = wy1 - wy0;
    window.assign(static_cast<std::size_t>(ww) * wh, 0.f);
    for (int y = my0; y < my1; ++y) {
      const std::uint8_t* row = m.region.ptr<std::uint8_t>(y + lb.top - m.y0);
      float* dst = window.data() + static_cast<std::size_t>(y - wy0) * ww;
      for (int x = mx0; x < mx1; ++x) dst[x - wx0] = row[x + lb.left - m.x0];
    }
    int oy = 0, ox = 0;
    const auto sty = SubTable(ty, wy0, wy1 - 1, &oy), stx = SubTable(tx, wx0, wx1 - 1, &ox);
    if (sty.empty() || stx.empty()) continue;
    const sam::ThresholdedMap r =
        sam::ResampleThreshold(window.data(), wh, ww, sty, stx, 0.5f, 0.5f, 0.5f, &scratch);
    if (r.region.empty() || r.count_mid == 0) continue;
    Segment s = MakeSegment(sam::EncodeRegion(r.region, ox + r.x0, oy + r.y0, image_h, image_w));
    s.predicted_iou = d.score;
    out.push_back(std::move(s));
  }
  return out;
}

// The declared ranges (FastSamOptions::Describe), then the one rule beside
// them (SegmenterOptions::IsValid has it too): a multiple of 32.
void CheckFastSamOptions(const FastSamOptions& o) {
  std::string error;
  if (!fields::CheckRanges(o, &error)) throw Error("segmenter.fastsam." + error);
  Require(o.image_size % 32 == 0,
          "segmenter.fastsam.image_size must be a multiple of 32, got " + std::to_string(o.image_size));
}

}  // namespace robohop::models::fastsam
