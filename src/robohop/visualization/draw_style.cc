#include "robohop/visualization/draw_style.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"

namespace robohop::vis {
namespace {
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kDark(20, 20, 20);
}  // namespace

cv::Scalar HsvColor(double h, double s, double v) {
  h = std::fmod(std::fmod(h, 360.0) + 360.0, 360.0) / 60.0;
  const int i = static_cast<int>(h) % 6;
  const double f = h - std::floor(h);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  const double rgb[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
  return {255 * rgb[i][2], 255 * rgb[i][1], 255 * rgb[i][0]};
}

cv::Scalar DistinctColor(std::size_t k, double s, double v) {
  return HsvColor(25.0 + 137.50776 * static_cast<double>(k), s, v);
}

std::string LinkCountText(std::size_t inter, std::size_t cross_session) {
  auto count = [](std::size_t n, const char* kind) {
    return std::to_string(n) + " " + kind + (n == 1 ? " edge" : " edges");
  };
  if (cross_session == 0) return count(inter, "inter");
  return (inter > 0 ? count(inter, "inter") + ", " : std::string()) + count(cross_session, "cross-session");
}

std::string SessionLabel(const TopologicalMap& map, std::uint32_t session) {
  if (session < map.sessions.size() && !map.sessions[session].name.empty()) return map.sessions[session].name;
  return "session " + std::to_string(session);
}

void DrawDashedRect(cv::Mat& canvas, const cv::Rect& box, const cv::Scalar& color, int thickness, int dash) {
  const int t = std::max(1, thickness), on = std::max(1, dash), period = on + std::max(1, dash * 2 / 3);
  const cv::Rect clip(0, 0, canvas.cols, canvas.rows);
  auto fill = [&](cv::Rect r) {
    r &= clip;
    if (r.area() > 0) canvas(r).setTo(color);
  };
  // Dashes start at each corner, so the corners are always drawn.
  for (int x = 0; x < box.width; x += period) {
    const int w = std::min(on, box.width - x);
    fill({box.x + x, box.y, w, t});
    fill({box.x + x, box.y + box.height - t, w, t});
  }
  for (int y = 0; y < box.height; y += period) {
    const int h = std::min(on, box.height - y);
    fill({box.x, box.y + y, t, h});
    fill({box.x + box.width - t, box.y + y, t, h});
  }
}

cv::Scalar RedToGreen(double t) { return HsvColor(120.0 * std::clamp(t, 0.0, 1.0), 0.85, 0.95); }

cv::Scalar TextColorOn(const cv::Scalar& bg) {
  const double luma = 0.114 * bg[0] + 0.587 * bg[1] + 0.299 * bg[2];
  return luma > 140 ? cv::Scalar(15, 15, 15) : cv::Scalar(250, 250, 250);
}

Style StyleFor(const cv::Size& canvas) {
  Style s;
  s.unit = std::clamp(std::min(canvas.width, canvas.height) / 270.0, 0.95, 2.6);
  s.font_scale = 0.42 * s.unit;
  s.outline = s.unit < 1.6 ? 1 : 2;
  s.dot_radius = static_cast<int>(std::lround(3 * s.unit));
  s.pad = static_cast<int>(std::lround(3 * s.unit));
  return s;
}

const Frame& CheckedFrame(const TopologicalMap& map, FrameId frame, const std::string& what) {
  Require(frame.valid() && frame.value < map.frames.size(),
          what + ": frame " + std::to_string(frame.value) + " is outside the map (" +
              std::to_string(map.frames.size()) + " frames)");
  const Frame& f = map.frames[frame.value];
  Require(f.width > 0 && f.height > 0,
          what + ": frame " + std::to_string(frame.value) + " has no size");
  return f;
}

cv::Mat PrepareImage(const cv::Mat& image, const cv::Size& size, const std::string& what) {
  if (image.empty()) return cv::Mat(size, CV_8UC3, cv::Scalar::all(128));
  Require(image.depth() == CV_8U, what + ": image must be 8-bit");
  cv::Mat bgr;
  switch (image.channels()) {
    case 1: cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR); break;
    case 3: bgr = image.clone(); break;
    case 4: cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR); break;
    default: throw Error(what + ": image must have 1, 3 or 4 channels");
  }
  if (bgr.size() != size) cv::resize(bgr, bgr, size, 0, 0, cv::INTER_AREA);
  return bgr;
}

cv::Mat SegmentMask(const Segment& segment, const cv::Size& size) {
  if (segment.mask.height <= 0 || segment.mask.width <= 0) return cv::Mat::zeros(size, CV_8U);
  cv::Mat mask = DecodeMask(segment.mask);
  if (mask.size() != size) cv::resize(mask, mask, size, 0, 0, cv::INTER_NEAREST);
  return mask;
}

void FillMask(cv::Mat& canvas, const cv::Mat& mask, const cv::Scalar& color, double alpha) {
  const cv::Rect box = cv::boundingRect(mask);
  if (box.empty()) return;
  cv::Mat roi = canvas(box), blended;
  cv::addWeighted(roi, 1 - alpha, cv::Mat(box.size(), CV_8UC3, color), alpha, 0, blended);
  blended.copyTo(roi, mask(box));
}

void OutlineMask(cv::Mat& canvas, const cv::Mat& mask, const cv::Scalar& color, int thickness,
                 bool halo) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  if (halo) cv::drawContours(canvas, contours, -1, kDark, thickness + 2, cv::LINE_AA);
  cv::drawContours(canvas, contours, -1, color, thickness, cv::LINE_AA);
}

void DrawDot(cv::Mat& canvas, cv::Point2f p, const cv::Scalar& color, int radius) {
  const cv::Point c(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  cv::circle(canvas, c, radius + 1, kDark, cv::FILLED, cv::LINE_AA);
  cv::circle(canvas, c, radius, color, cv::FILLED, cv::LINE_AA);
}

void DrawHaloLine(cv::Mat& canvas, cv::Point2f p, cv::Point2f q, const cv::Scalar& color,
                  int thickness, bool arrow) {
  // Sub-pixel precision (shift 4) for smooth anti-aliased lines.
  auto fixed = [](cv::Point2f v) {
    return cv::Point(static_cast<int>(std::lround(v.x * 16)), static_cast<int>(std::lround(v.y * 16)));
  };
  if (!arrow) {
    cv::line(canvas, fixed(p), fixed(q), kDark, thickness + 2, cv::LINE_AA, 4);
    cv::line(canvas, fixed(p), fixed(q), color, thickness, cv::LINE_AA, 4);
    return;
  }
  const double len = std::max(1.0, static_cast<double>(std::hypot(q.x - p.x, q.y - p.y)));
  const double tip = std::clamp((6.0 + 3.0 * thickness) / len, 0.08, 0.45);
  cv::arrowedLine(canvas, fixed(p), fixed(q), kDark, thickness + 2, cv::LINE_AA, 4, tip);
  cv::arrowedLine(canvas, fixed(p), fixed(q), color, thickness, cv::LINE_AA, 4, tip);
}

cv::Size TextSize(const std::string& text, const Style& style, int* baseline) {
  int base = 0;
  const cv::Size s = cv::getTextSize(text, kFont, style.font_scale, 1, &base);
  if (baseline) *baseline = base;
  return s;
}

std::vector<std::string> WrapLines(const std::vector<std::string>& lines, int width,
                                   const Style& style) {
  std::vector<std::string> out;
  for (const std::string& line : lines) {
    // Break after " | " or ", " where the text would overflow.
    std::string rest = line;
    while (TextSize(rest, style).width > width) {
      std::size_t cut = std::string::npos;
      for (std::size_t pos = 0; pos < rest.size(); ++pos) {
        const bool bar = rest.compare(pos, 3, " | ") == 0, comma = rest.compare(pos, 2, ", ") == 0;
        if (!bar && !comma) continue;
        if (TextSize(rest.substr(0, pos + (comma ? 1 : 0)), style).width > width) break;
        cut = pos;
      }
      if (cut == std::string::npos || cut == 0) break;
      const bool bar = rest.compare(cut, 3, " | ") == 0;
      out.push_back(rest.substr(0, cut + (bar ? 0 : 1)));
      rest = rest.substr(cut + (bar ? 3 : 2));
    }
    out.push_back(rest);
  }
  return out;
}

int CaptionHeight(std::size_t lines, const Style& style) {
  if (lines == 0) return 0;
  int base = 0;
  const int line_h = TextSize("Ag", style, &base).height + base + style.pad;
  return static_cast<int>(lines) * line_h + style.pad;
}

int DrawCaption(cv::Mat& canvas, const std::vector<std::string>& raw_lines, const Style& style,
                bool top) {
  if (raw_lines.empty()) return 0;
  const std::vector<std::string> lines = WrapLines(raw_lines, canvas.cols - 4 * style.pad, style);
  int base = 0;
  const int line_h = TextSize("Ag", style, &base).height + base + style.pad;
  const int strip_h = std::min(canvas.rows, CaptionHeight(lines.size(), style));
  const cv::Rect strip(0, top ? 0 : canvas.rows - strip_h, canvas.cols, strip_h);
  cv::Mat roi = canvas(strip);
  roi.convertTo(roi, -1, 0.35);  // dark translucent background
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const cv::Point org(strip.x + 2 * style.pad,
                        strip.y + style.pad + static_cast<int>(i + 1) * line_h - base - style.pad / 2);
    cv::putText(canvas, lines[i], org, kFont, style.font_scale, cv::Scalar(245, 245, 245), 1,
                cv::LINE_AA);
  }
  return strip_h;
}

cv::Size LabelSize(const std::string& text, const Style& style) {
  int base = 0;
  const cv::Size ts = TextSize(text, style, &base);
  return {ts.width + 2 * style.pad, ts.height + base + style.pad};
}

void DrawLabelBox(cv::Mat& canvas, const std::string& text, cv::Rect box,
                  const cv::Scalar& background, const Style& style) {
  int base = 0;
  TextSize(text, style, &base);
  box.x = std::clamp(box.x, 0, std::max(0, canvas.cols - box.width));
  box.y = std::clamp(box.y, 0, std::max(0, canvas.rows - box.height));
  cv::rectangle(canvas, box, kDark, 1 + style.outline, cv::LINE_AA);
  cv::rectangle(canvas, box, background, cv::FILLED);
  cv::putText(canvas, text, {box.x + style.pad, box.y + box.height - base - style.pad / 2}, kFont,
              style.font_scale, TextColorOn(background), 1, cv::LINE_AA);
}

}  // namespace robohop::vis
