// DrawFrame and DrawMatches.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/visualization/draw.h"
#include "robohop/visualization/draw_style.h"

namespace robohop {
namespace {

using vis::Style;

void RequireSegments(const TopologicalMap& map, const std::string& what) {
  Require(map.segments.size() == map.nodes.size(),
          what + ": map has " + std::to_string(map.segments.size()) + " segments for " +
              std::to_string(map.nodes.size()) + " nodes");
}

std::string FrameTitle(const Frame& f) {
  std::string title = "frame " + std::to_string(f.id.value);
  if (!f.source_path.empty())
    title += " (" + std::filesystem::path(f.source_path).filename().string() + ")";
  return title;
}

std::string Fixed2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

bool InRange(NodeId n, std::pair<NodeId, NodeId> range) {
  return range.first <= n && n < range.second;
}

// Node ids of a frame, larger segments first (so smaller ones stay visible).
std::vector<std::uint32_t> ByAreaDescending(const TopologicalMap& map, FrameId frame) {
  const auto [first, last] = map.FrameNodes(frame);
  std::vector<std::uint32_t> ids(last.value - first.value);
  std::iota(ids.begin(), ids.end(), first.value);
  std::stable_sort(ids.begin(), ids.end(), [&](std::uint32_t x, std::uint32_t y) {
    return map.segments[x].area > map.segments[y].area;
  });
  return ids;
}

cv::Point2f Centroid(const TopologicalMap& map, std::uint32_t node, cv::Point2f offset = {0, 0}) {
  return {map.nodes[node].x + offset.x, map.nodes[node].y + offset.y};
}

// Bottom strip of DrawMatches: the links by kind and a red-to-green legend
// bar.
void DrawSimilarityLegend(cv::Mat& canvas, std::size_t inter, std::size_t cross_session, double lo, double hi,
                          const Style& st) {
  const std::string count = vis::LinkCountText(inter, cross_session);
  if (inter + cross_session == 0) {
    vis::DrawCaption(canvas, {count}, st, false);
    return;
  }
  const std::string left = count + " | similarity " + Fixed2(lo), right = Fixed2(hi);
  const int strip_h = vis::DrawCaption(canvas, {left}, st, false);
  int base = 0;
  const cv::Size ls = vis::TextSize(left, st, &base);
  const int bar_w = static_cast<int>(80 * st.unit), bar_h = ls.height;
  const int x0 = 2 * st.pad + ls.width + 2 * st.pad;
  const int y0 = canvas.rows - strip_h + (strip_h - bar_h) / 2;
  if (x0 + bar_w + vis::TextSize(right, st).width + 3 * st.pad > canvas.cols) return;
  for (int x = 0; x < bar_w; ++x)
    cv::line(canvas, {x0 + x, y0}, {x0 + x, y0 + bar_h - 1}, vis::RedToGreen(x / (bar_w - 1.0)));
  cv::putText(canvas, right, {x0 + bar_w + 2 * st.pad, y0 + bar_h}, cv::FONT_HERSHEY_SIMPLEX,
              st.font_scale, cv::Scalar(245, 245, 245), 1, cv::LINE_AA);
}

}  // namespace

cv::Mat DrawFrame(const TopologicalMap& map, FrameId frame, const cv::Mat& image) {
  const Frame& f = vis::CheckedFrame(map, frame, "DrawFrame");
  RequireSegments(map, "DrawFrame");
  const cv::Size size(f.width, f.height);
  cv::Mat canvas = vis::PrepareImage(image, size, "DrawFrame");
  const Style st = vis::StyleFor(size);
  const auto range = map.FrameNodes(frame);
  const auto order = ByAreaDescending(map, frame);
  for (std::uint32_t n : order) {
    const cv::Scalar color = vis::DistinctColor(n - range.first.value);
    const cv::Mat mask = vis::SegmentMask(map.segments[n], size);
    vis::FillMask(canvas, mask, color, 0.4);
    vis::OutlineMask(canvas, mask, color, st.outline, false);
  }
  std::size_t intra = 0;
  for (const Edge& e : map.edges) {
    if (e.type != EdgeType::kIntra || !InRange(e.source, range) || !InRange(e.target, range)) continue;
    vis::DrawHaloLine(canvas, Centroid(map, e.source.value), Centroid(map, e.target.value),
                      cv::Scalar(235, 235, 235), 1);
    ++intra;
  }
  for (std::uint32_t n : order)
    vis::DrawDot(canvas, Centroid(map, n), vis::DistinctColor(n - range.first.value), st.dot_radius);
  const std::size_t count = order.size();
  vis::DrawCaption(canvas,
                   {FrameTitle(f) + " | " + std::to_string(count) +
                    (count == 1 ? " segment | " : " segments | ") + std::to_string(intra) +
                    (intra == 1 ? " intra edge" : " intra edges")},
                   st);
  return canvas;
}

cv::Mat DrawMatches(const TopologicalMap& map, FrameId a, const cv::Mat& image_a, FrameId b,
                    const cv::Mat& image_b) {
  const Frame& fa = vis::CheckedFrame(map, a, "DrawMatches");
  const Frame& fb = vis::CheckedFrame(map, b, "DrawMatches");
  RequireSegments(map, "DrawMatches");
  const cv::Size sa(fa.width, fa.height), sb(fb.width, fb.height);
  cv::Mat ca = vis::PrepareImage(image_a, sa, "DrawMatches (image_a)");
  cv::Mat cb = vis::PrepareImage(image_b, sb, "DrawMatches (image_b)");
  const auto ra = map.FrameNodes(a), rb = map.FrameNodes(b);

  struct Match { std::uint32_t na, nb; float similarity; };
  std::vector<Match> matches;
  std::size_t cross_session = 0;
  for (const Edge& e : map.edges) {
    if (!JoinsImages(e.type)) continue;  // inter-image and cross-session links
    const std::size_t before = matches.size();
    if (InRange(e.source, ra) && InRange(e.target, rb)) matches.push_back({e.source.value, e.target.value, e.similarity});
    else if (InRange(e.target, ra) && InRange(e.source, rb)) matches.push_back({e.target.value, e.source.value, e.similarity});
    if (matches.size() > before && e.type == EdgeType::kCrossSession) ++cross_session;
  }
  std::stable_sort(matches.begin(), matches.end(), [&](const Match& x, const Match& y) {
    return map.nodes[x.na].x < map.nodes[y.na].x;  // colours spread left to right
  });
  double lo = 1, hi = 0;
  for (const Match& m : matches) { lo = std::min<double>(lo, m.similarity); hi = std::max<double>(hi, m.similarity); }
  const double span = std::max(hi - lo, 1e-6);

  // A colour per matched node (its first match decides).
  std::vector<int> color_of(map.nodes.size(), -1);
  for (std::size_t k = 0; k < matches.size(); ++k) {
    if (color_of[matches[k].na] < 0) color_of[matches[k].na] = static_cast<int>(k);
    if (color_of[matches[k].nb] < 0) color_of[matches[k].nb] = color_of[matches[k].na];
  }
  const Style st = vis::StyleFor({std::max(sa.width, sb.width), std::max(sa.height, sb.height)});
  auto draw_side = [&](cv::Mat& canvas, FrameId frame, const Frame& f) {
    for (std::uint32_t n : ByAreaDescending(map, frame)) {
      const cv::Mat mask = vis::SegmentMask(map.segments[n], canvas.size());
      if (color_of[n] < 0) {
        vis::OutlineMask(canvas, mask, cv::Scalar(210, 210, 210), 1, false);
        continue;
      }
      const cv::Scalar color = vis::DistinctColor(color_of[n]);
      vis::FillMask(canvas, mask, color, 0.45);
      vis::OutlineMask(canvas, mask, color, st.outline, true);
    }
    vis::DrawCaption(canvas, {FrameTitle(f)}, st);
  };
  draw_side(ca, a, fa);
  draw_side(cb, b, fb);

  cv::Mat out(std::max(sa.height, sb.height), sa.width + sb.width, CV_8UC3, cv::Scalar(30, 30, 30));
  ca.copyTo(out(cv::Rect(0, 0, sa.width, sa.height)));
  cb.copyTo(out(cv::Rect(sa.width, 0, sb.width, sb.height)));
  // A thin dark seam between the two images.
  cv::rectangle(out, cv::Rect(sa.width - 1, 0, 2, out.rows), cv::Scalar(25, 25, 25), cv::FILLED);
  const cv::Point2f shift(static_cast<float>(sa.width), 0);
  // Weakest first, so the strongest matches are drawn on top.
  std::vector<std::size_t> by_sim(matches.size());
  std::iota(by_sim.begin(), by_sim.end(), 0);
  std::stable_sort(by_sim.begin(), by_sim.end(), [&](std::size_t x, std::size_t y) {
    return matches[x].similarity < matches[y].similarity;
  });
  for (std::size_t k : by_sim) {
    const Match& m = matches[k];
    const double t = hi - lo < 1e-6 ? 1.0 : (m.similarity - lo) / span;
    vis::DrawHaloLine(out, Centroid(map, m.na), Centroid(map, m.nb, shift), vis::RedToGreen(t),
                      st.outline + 1);
  }
  for (const Match& m : matches) {
    vis::DrawDot(out, Centroid(map, m.na), vis::DistinctColor(color_of[m.na]), st.dot_radius);
    vis::DrawDot(out, Centroid(map, m.nb, shift), vis::DistinctColor(color_of[m.nb]), st.dot_radius);
  }
  DrawSimilarityLegend(out, matches.size() - cross_session, cross_session, lo, hi, st);
  return out;
}

}  // namespace robohop
