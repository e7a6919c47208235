// DrawHeatmap.
#include "robohop/visualization/heatmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/visualization/draw_style.h"

namespace robohop {

bool HeatmapOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) { if (error) *error = m; return false; };
  if (!auto_range && !(std::isfinite(vmin) && std::isfinite(vmax) && vmin < vmax))
    return fail("heatmap option vmin must be finite and below vmax");
  if (decimals < 0 || decimals > 6) return fail("heatmap option decimals must be in [0, 6]");
  if (cell_width < 24 || cell_width > 1024) return fail("heatmap option cell_width must be in [24, 1024]");
  if (cell_height < 16 || cell_height > 1024)
    return fail("heatmap option cell_height must be in [16, 1024]");
  return true;
}

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(30, 30, 30);

// Viridis at t in [0, 1] (BGR), from OpenCV's colormap.
cv::Scalar Viridis(double t) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(i) = static_cast<std::uint8_t>(i);
    cv::Mat colored;
    cv::applyColorMap(ramp, colored, cv::COLORMAP_VIRIDIS);
    return colored;
  }();
  const int i = std::clamp(static_cast<int>(std::lround(t * 255.0)), 0, 255);
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, i);
  return {double(c[0]), double(c[1]), double(c[2])};
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

cv::Size Text(const std::string& s, double scale, int thickness = 1) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &base);
}

// Draws `s` centred on `c` (both axes).
void PutCentred(cv::Mat& img, const std::string& s, cv::Point2d c, double scale,
                const cv::Scalar& color, int thickness = 1) {
  const cv::Size t = Text(s, scale, thickness);
  cv::putText(img, s, cv::Point(int(std::lround(c.x - t.width / 2.0)), int(std::lround(c.y + t.height / 2.0))),
              kFont, scale, color, thickness, cv::LINE_AA);
}

// Draws `s` rotated by 90 degrees (reading bottom to top) centred on `c`.
void PutVertical(cv::Mat& img, const std::string& s, cv::Point c, double scale) {
  const cv::Size t = Text(s, scale);
  cv::Mat strip(t.height + 8, t.width + 4, CV_8UC3, cv::Scalar::all(255));
  cv::putText(strip, s, cv::Point(2, t.height + 3), kFont, scale, kInk, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect box(c.x - rotated.cols / 2, c.y - rotated.rows / 2, rotated.cols, rotated.rows);
  box &= cv::Rect(0, 0, img.cols, img.rows);
  rotated(cv::Rect(0, 0, box.width, box.height)).copyTo(img(box));
}

}  // namespace

cv::Mat DrawHeatmap(const std::vector<std::vector<double>>& values, const HeatmapOptions& o) {
  std::string error;
  Require(o.IsValid(&error), error);
  Require(!values.empty() && !values[0].empty(), "heatmap: the grid is empty");
  const std::size_t rows = values.size(), cols = values[0].size();
  for (const auto& r : values) Require(r.size() == cols, "heatmap: the grid's rows differ in length");
  Require(o.x_ticks.empty() || o.x_ticks.size() == cols,
          "heatmap: x_ticks has " + std::to_string(o.x_ticks.size()) + " labels for " +
              std::to_string(cols) + " columns");
  Require(o.y_ticks.empty() || o.y_ticks.size() == rows,
          "heatmap: y_ticks has " + std::to_string(o.y_ticks.size()) + " labels for " +
              std::to_string(rows) + " rows");
  auto x_tick = [&](std::size_t c) { return o.x_ticks.empty() ? std::to_string(c) : o.x_ticks[c]; };
  auto y_tick = [&](std::size_t r) { return o.y_ticks.empty() ? std::to_string(r) : o.y_ticks[r]; };

  double lo = o.vmin, hi = o.vmax;
  if (o.auto_range) {
    lo = INFINITY, hi = -INFINITY;
    for (const auto& r : values)
      for (double v : r)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    if (hi <= lo) lo -= 0.5, hi += 0.5;
  }

  const double cell_scale = std::clamp(o.cell_height / 90.0, 0.4, 1.2);
  const double tick_scale = 0.5, label_scale = 0.55, title_scale = 0.62;
  const int pad = 14, bar_w = 18, bar_gap = 14;
  int y_tick_w = 0, bar_tick_w = 0;
  for (std::size_t r = 0; r < rows; ++r) y_tick_w = std::max(y_tick_w, Text(y_tick(r), tick_scale).width);
  for (double v : {lo, hi, (lo + hi) / 2})
    bar_tick_w = std::max(bar_tick_w, Text(Fixed(v, o.decimals), tick_scale).width);
  const int line_h = Text("Ag", label_scale).height + 10;
  const int left = pad + (o.y_label.empty() ? 0 : line_h + 4) + y_tick_w + 8;
  const int top = pad + (o.title.empty() ? 0 : Text("Ag", title_scale, 2).height + 16);
  const int grid_w = static_cast<int>(cols) * o.cell_width;
  const int grid_h = static_cast<int>(rows) * o.cell_height;
  const int bottom = 8 + Text("Ag", tick_scale).height + 10 + (o.x_label.empty() ? 0 : line_h) + pad;
  // Wide titles and x labels widen the figure (the grid stays left).
  int width = left + grid_w + bar_gap + bar_w + 6 + bar_tick_w + pad;
  const int title_w = o.title.empty() ? 0 : Text(o.title, title_scale, 2).width;
  const int x_label_w = o.x_label.empty() ? 0 : Text(o.x_label, label_scale).width;
  width = std::max({width, title_w + 2 * pad, x_label_w + 2 * pad});
  cv::Mat img(top + grid_h + bottom, width, CV_8UC3, cv::Scalar::all(255));
  // Centred on the grid where that fits in the figure.
  auto centre_x = [&](int text_w) {
    return std::clamp(left + grid_w / 2.0, pad + text_w / 2.0, width - pad - text_w / 2.0);
  };

  if (!o.title.empty())
    PutCentred(img, o.title, {centre_x(title_w), pad + Text("Ag", title_scale, 2).height / 2.0 + 2},
               title_scale, kInk, 2);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const cv::Rect cell(left + static_cast<int>(c) * o.cell_width, top + static_cast<int>(r) * o.cell_height,
                          o.cell_width, o.cell_height);
      const double v = values[r][c];
      const bool finite = std::isfinite(v);
      const cv::Scalar fill = finite ? Viridis((std::clamp(v, lo, hi) - lo) / (hi - lo)) : cv::Scalar::all(190);
      cv::rectangle(img, cell, fill, cv::FILLED);
      cv::rectangle(img, cell, cv::Scalar::all(255), 1);
      PutCentred(img, finite ? Fixed(v, o.decimals) : "n/a",
                 {cell.x + cell.width / 2.0, cell.y + cell.height / 2.0}, cell_scale,
                 vis::TextColorOn(fill), cell_scale > 0.7 ? 2 : 1);
    }
  }
  cv::rectangle(img, cv::Rect(left - 1, top - 1, grid_w + 2, grid_h + 2), kInk, 1);
  // Ticks.
  for (std::size_t c = 0; c < cols; ++c)
    PutCentred(img, x_tick(c), {left + (c + 0.5) * o.cell_width, top + grid_h + 8 + Text("Ag", tick_scale).height / 2.0},
               tick_scale, kInk);
  for (std::size_t r = 0; r < rows; ++r) {
    const cv::Size t = Text(y_tick(r), tick_scale);
    cv::putText(img, y_tick(r), cv::Point(left - 8 - t.width, int(top + (r + 0.5) * o.cell_height + t.height / 2.0)),
                kFont, tick_scale, kInk, 1, cv::LINE_AA);
  }
  if (!o.x_label.empty())
    PutCentred(img, o.x_label, {centre_x(x_label_w), top + grid_h + 8 + Text("Ag", tick_scale).height + 10 + line_h / 2.0},
               label_scale, kInk);
  if (!o.y_label.empty()) {  // shrunk to the grid's height when longer
    const double fit = std::min(1.0, (grid_h - 4.0) / std::max(1, Text(o.y_label, label_scale).width));
    PutVertical(img, o.y_label, {pad + line_h / 2, top + grid_h / 2}, label_scale * fit);
  }
  // Colour bar with its range.
  const int bx = left + grid_w + bar_gap;
  for (int y = 0; y < grid_h; ++y)
    cv::line(img, {bx, top + y}, {bx + bar_w - 1, top + y}, Viridis(1.0 - double(y) / std::max(1, grid_h - 1)));
  cv::rectangle(img, cv::Rect(bx - 1, top - 1, bar_w + 2, grid_h + 2), kInk, 1);
  const int bar_dec = o.decimals;
  const int th = Text("0", tick_scale).height;
  cv::putText(img, Fixed(hi, bar_dec), {bx + bar_w + 6, top + th}, kFont, tick_scale, kInk, 1, cv::LINE_AA);
  cv::putText(img, Fixed((lo + hi) / 2, bar_dec), {bx + bar_w + 6, top + grid_h / 2 + th / 2}, kFont, tick_scale,
              kInk, 1, cv::LINE_AA);
  cv::putText(img, Fixed(lo, bar_dec), {bx + bar_w + 6, top + grid_h}, kFont, tick_scale, kInk, 1, cv::LINE_AA);
  return img;
}

}  // namespace robohop
