// DrawPanoPlan.
#include "robohop/visualization/draw_pano.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/visualization/draw.h"
#include "robohop/visualization/draw_style.h"

namespace robohop {
namespace {

const cv::Scalar kDark(20, 20, 20);

// Polyline points with x unwrapped (each point within half a turn of the
// previous one), so that a curve crossing the seam stays one curve.
std::vector<cv::Point2d> Unwrap(std::vector<cv::Point2d> pts, double width) {
  for (std::size_t i = 1; i < pts.size(); ++i) {
    while (pts[i].x - pts[i - 1].x > width / 2) pts[i].x -= width;
    while (pts[i].x - pts[i - 1].x < -width / 2) pts[i].x += width;
  }
  return pts;
}

cv::Point Fixed(cv::Point2d p) {
  return {static_cast<int>(std::lround(p.x * 16)), static_cast<int>(std::lround(p.y * 16))};
}

// Dashes along an (unwrapped) polyline, drawn three times shifted by a full
// turn so that whatever crosses the seam shows on both sides.
void DashedPolyline(cv::Mat& canvas, const std::vector<cv::Point2d>& pts, const cv::Scalar& color,
                    int thickness, double dash, double gap) {
  for (double shift : {-1.0, 0.0, 1.0}) {
    for (int pass = 0; pass < 2; ++pass) {
      double phase = 0;  // position within the current dash+gap period
      for (std::size_t i = 1; i < pts.size(); ++i) {
        cv::Point2d a = pts[i - 1], b = pts[i];
        a.x += shift * canvas.cols;
        b.x += shift * canvas.cols;
        const double len = cv::norm(b - a);
        double t = 0;
        while (t < len) {
          const bool on = phase < dash;
          const double step = std::min(len - t, on ? dash - phase : dash + gap - phase);
          if (on) {
            const cv::Point2d p = a + (b - a) * (t / len), q = a + (b - a) * ((t + step) / len);
            cv::line(canvas, Fixed(p), Fixed(q), pass == 0 ? kDark : color,
                     pass == 0 ? thickness + 2 : thickness, cv::LINE_AA, 4);
          }
          t += step;
          phase = std::fmod(phase + step, dash + gap);
        }
      }
    }
  }
}

// A line from p to q the short way round the panorama.
void WrappedLine(cv::Mat& canvas, cv::Point2d p, cv::Point2d q, const cv::Scalar& color,
                 int thickness, bool arrow) {
  q = Unwrap({p, q}, canvas.cols)[1];
  for (double shift : {-1.0, 0.0, 1.0}) {
    const cv::Point2f a(static_cast<float>(p.x + shift * canvas.cols), static_cast<float>(p.y));
    const cv::Point2f b(static_cast<float>(q.x + shift * canvas.cols), static_cast<float>(q.y));
    vis::DrawHaloLine(canvas, a, b, color, thickness, arrow);
  }
}

}  // namespace

cv::Mat DrawPanoPlan(const TopologicalMap& map, const PlanResult& plan, const cv::Mat& panorama,
                     const std::vector<PanoView>& views, const std::string& title) {
  Require(views.size() == map.NumFrames(),
          "DrawPanoPlan: " + std::to_string(views.size()) + " panorama views for a map of " +
              std::to_string(map.NumFrames()) + " frames (the map must be built from the split's frames, in order)");
  Require(map.segments.size() == map.nodes.size(), "DrawPanoPlan: the map's segments do not match its nodes");
  Require(!panorama.empty(), "DrawPanoPlan: the panorama image is empty");
  const double scale = std::max(1.0, static_cast<double>(kPanoPlanMinWidth) / panorama.cols);
  const cv::Size size(static_cast<int>(std::lround(panorama.cols * scale)),
                      static_cast<int>(std::lround(panorama.rows * scale)));
  cv::Mat canvas = vis::PrepareImage(panorama, panorama.size(), "DrawPanoPlan panorama");
  cv::resize(canvas, canvas, size, 0, 0, cv::INTER_LINEAR);
  canvas.convertTo(canvas, -1, 0.8, 10);  // a little muted, so that colours stand out
  const vis::Style st = vis::StyleFor({size.width / 3, size.height});

  const bool found = plan.status == PlanResult::Status::kFound && !plan.nodes.empty();
  std::vector<FrameId> frames = found ? PlanFrames(map, plan) : std::vector<FrameId>{};
  std::map<std::uint32_t, std::size_t> colour_of;  // frame -> index into frames
  for (std::size_t k = 0; k < frames.size(); ++k) colour_of[frames[k].value] = k;
  auto frame_colour = [&](FrameId f) { return vis::DistinctColor(colour_of.at(f.value), 0.85, 1.0); };

  // Direction -> canvas pixel, and a node's centroid on the canvas.
  auto to_canvas = [&](LonLat d) { return LonLatToPanoPixel(d, size); };
  auto centroid = [&](NodeId id) {
    const Node& n = map.nodes[id.value];
    const Frame& fr = map.frames[n.frame.value];
    const PanoView& v = views[n.frame.value];
    const double sx = static_cast<double>(v.width) / fr.width, sy = static_cast<double>(v.height) / fr.height;
    return to_canvas(ViewPixelToLonLat(v, {(n.x + 0.5) * sx, (n.y + 0.5) * sy}));
  };

  // Segments, frame by frame: masks taken onto the panorama by the inverse
  // mapping (each canvas pixel looks up the frame pixel that sees it).
  std::map<std::uint32_t, cv::Rect> extent;  // node -> its projected masks' box
  for (FrameId f : frames) {
    const PanoView& v = views[f.value];
    cv::Mat mx, my;
    PanoToViewMaps(v, size, &mx, &my);
    const cv::Scalar colour = frame_colour(f);
    for (NodeId id : plan.nodes) {
      if (map.nodes[id.value].frame != f) continue;
      const cv::Mat mask = vis::SegmentMask(map.segments[id.value], {v.width, v.height});
      cv::Mat on_pano;
      cv::remap(mask, on_pano, mx, my, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
      const cv::Rect box = cv::boundingRect(on_pano);
      if (!box.empty() && box.width < size.width / 2) {  // not split by the seam
        cv::Rect& b = extent[id.value];
        b = b.empty() ? box : (b | box);
      }
      vis::FillMask(canvas, on_pano, colour, 0.25);
      vis::OutlineMask(canvas, on_pano, colour, st.outline + 1, true);
    }
  }
  // Fields of view as dashed outlines: the frame's border, sampled densely
  // (its edges are curves on the panorama), with a label at the top.
  for (FrameId f : frames) {
    const PanoView& v = views[f.value];
    std::vector<cv::Point2d> border;
    const int n = 64;
    for (int i = 0; i < n; ++i) border.push_back(to_canvas(ViewPixelToLonLat(v, {v.width * double(i) / n, 0})));
    for (int i = 0; i < n; ++i) border.push_back(to_canvas(ViewPixelToLonLat(v, {double(v.width), v.height * double(i) / n})));
    for (int i = 0; i < n; ++i)
      border.push_back(to_canvas(ViewPixelToLonLat(v, {v.width * (1 - double(i) / n), double(v.height)})));
    for (int i = 0; i <= n; ++i) border.push_back(to_canvas(ViewPixelToLonLat(v, {0, v.height * (1 - double(i) / n)})));
    DashedPolyline(canvas, Unwrap(border, size.width), frame_colour(f), st.outline + 1, 9 * st.unit, 6 * st.unit);
  }
  if (found) {
    // Path edges: inter-image steps (same segment, next frame) thin, hops
    // (intra-image edges) as arrows.
    for (std::size_t i = 0; i + 1 < plan.nodes.size(); ++i) {
      const bool hop = plan.edges[i].type == EdgeType::kIntra;
      WrappedLine(canvas, centroid(plan.nodes[i]), centroid(plan.nodes[i + 1]),
                  hop ? cv::Scalar(250, 250, 250) : cv::Scalar(200, 200, 200), hop ? st.outline + 2 : st.outline,
                  hop);
    }
    for (NodeId id : plan.nodes) {
      const cv::Point2d c = centroid(id);
      vis::DrawDot(canvas, cv::Point2f(float(c.x), float(c.y)), frame_colour(map.nodes[id.value].frame), st.dot_radius + 1);
    }
    // Frame labels at the top of each field of view, start and goal labels.
    // Frame labels just inside the top of each field of view, moved down a
    // row while they would cover a label placed before.
    std::vector<cv::Rect> placed;
    for (FrameId f : frames) {
      const PanoView& v = views[f.value];
      const cv::Point2d top = to_canvas(ViewPixelToLonLat(v, {v.width / 2.0, 0}));
      const std::string text = "frame " + std::to_string(f.value);
      const cv::Size ls = vis::LabelSize(text, st);
      cv::Rect box(int(top.x) - ls.width / 2, int(top.y) + 4, ls.width, ls.height);
      for (int row = 0; row < 6; ++row) {
        bool clear = true;
        for (const cv::Rect& r : placed) clear = clear && (r & (box + cv::Point(-3, -3) + cv::Size(6, 6))).empty();
        if (clear) break;
        box.y += ls.height + 3;
      }
      placed.push_back(box);
      vis::DrawLabelBox(canvas, text, box, frame_colour(f), st);
    }
    for (int end = 0; end < 2; ++end) {
      const NodeId id = end == 0 ? plan.nodes.front() : plan.nodes.back();
      const cv::Point2d c = centroid(id);
      const std::string text = (end == 0 ? "start: node " : "goal: node ") + std::to_string(id.value);
      const cv::Size ls = vis::LabelSize(text, st);
      // Below the segment (above when there is no room), else below the dot.
      cv::Rect label(int(c.x) - ls.width / 2, int(c.y) + st.dot_radius + 6, ls.width, ls.height);
      const auto e = extent.find(id.value);
      if (e != extent.end()) {
        label.y = e->second.br().y + 4;
        if (label.br().y > size.height) label.y = e->second.y - 4 - ls.height;
      }
      vis::DrawLabelBox(canvas, text, label, frame_colour(map.nodes[id.value].frame), st);
    }
  }
  std::string summary;
  if (found) {
    int hops = 0;
    for (const PlanEdge& e : plan.edges) hops += e.type == EdgeType::kIntra ? 1 : 0;
    summary = std::to_string(plan.nodes.size()) + " segments, " + std::to_string(hops) + " intra-image hops, " +
              std::to_string(frames.size()) + " of " + std::to_string(map.NumFrames()) +
              " frames | dashed: the frames' fields of view, segments outlined in their frame's colour";
  } else {
    summary = "no plan: target unreachable";
  }
  vis::DrawCaption(canvas, {title.empty() ? summary : title + " | " + summary}, st);
  return canvas;
}

}  // namespace robohop
