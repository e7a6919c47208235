// DrawPlan.
#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "robohop/core/error.h"
#include "robohop/visualization/draw.h"
#include "robohop/visualization/draw_style.h"

namespace robohop {
namespace {

using vis::Style;

// "step 3", "steps 3-7", "steps 3-5, 9".
std::string StepRanges(const std::vector<std::size_t>& steps) {
  std::string out = steps.size() == 1 ? "step " : "steps ";
  for (std::size_t i = 0; i < steps.size();) {
    std::size_t j = i;
    while (j + 1 < steps.size() && steps[j + 1] == steps[j] + 1) ++j;
    if (i > 0) out += ", ";
    out += std::to_string(steps[i]);
    if (j > i) out += "-" + std::to_string(steps[j]);
    i = j + 1;
  }
  return out;
}

std::string Plural(std::size_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

cv::Mat NoPlanImage(const TopologicalMap& map, const PlanResult& plan) {
  cv::Size size(320, 240);
  if (!map.frames.empty() && map.frames[0].width > 0 && map.frames[0].height > 0)
    size = {map.frames[0].width, map.frames[0].height};
  if (size.width > kPlanMaxPanelWidth)
    size = {kPlanMaxPanelWidth, std::max(1, size.height * kPlanMaxPanelWidth / size.width)};
  cv::Mat out(size, CV_8UC3, cv::Scalar::all(128));
  vis::DrawCaption(out,
                   {plan.status == PlanResult::Status::kFound ? "no plan: empty path"
                                                              : "no plan: target unreachable"},
                   vis::StyleFor(size));
  return out;
}

struct PlanInfo {
  std::vector<std::size_t> track;  // per step
  std::vector<std::size_t> hop;    // per step: hop number (1-based), 0 when none
  std::size_t hops = 0;
  std::vector<char> cross_in;      // per step: reached from another session (issue 26)
  std::size_t crossings = 0;
  std::string crossed;             // "day -> night, night -> dusk": each pair once, in plan order
};

// The label of the session of plan step i's frame.
std::string StepSession(const TopologicalMap& map, const PlanResult& plan, std::size_t i) {
  return vis::SessionLabel(map, map.frames[vis::FrameOfStep(map, plan, i).value].session);
}

PlanInfo Analyze(const TopologicalMap& map, const PlanResult& plan) {
  PlanInfo info;
  info.track.resize(plan.nodes.size());
  info.hop.resize(plan.nodes.size());
  info.cross_in.resize(plan.nodes.size());
  std::vector<std::string> pairs;
  for (std::size_t i = 1; i < plan.nodes.size(); ++i) {
    const bool hop = vis::IsHop(map, plan, i);
    info.track[i] = info.track[i - 1] + (hop ? 1 : 0);
    if (hop) info.hop[i] = ++info.hops;
    if (!vis::IsCrossSession(map, plan, i)) continue;
    info.cross_in[i] = 1;
    ++info.crossings;
    const std::string pair = StepSession(map, plan, i - 1) + " -> " + StepSession(map, plan, i);
    if (std::find(pairs.begin(), pairs.end(), pair) == pairs.end()) pairs.push_back(pair);
  }
  for (const std::string& p : pairs) info.crossed += (info.crossed.empty() ? "" : ", ") + p;
  return info;
}

cv::Point2f Scaled(const Node& n, double sx, double sy) {
  return {static_cast<float>(n.x * sx), static_cast<float>(n.y * sy)};
}

// Puts labels above or below their segment or beside its dot, where they stay inside the
// panel, clear of the caption, the arrows and the labels placed before.
class LabelPlacer {
 public:
  LabelPlacer(cv::Size canvas, int min_y) : canvas_(canvas), min_y_(min_y) {}
  void AddObstacle(cv::Point2f p, cv::Point2f q) { lines_.push_back({p, q}); }
  void AddObstacle(const cv::Rect& box) { placed_.push_back(box); }
  // `centre`: the segment's dot; `segment`: its bounding box. Tries above
  // and below the segment first, then the four sides of the dot.
  cv::Rect Place(cv::Point2f centre, const cv::Rect& segment, int gap, cv::Size size) {
    const int cx = static_cast<int>(std::lround(centre.x)), cy = static_cast<int>(std::lround(centre.y));
    const cv::Rect candidates[6] = {
        {cx - size.width / 2, segment.y - gap - size.height, size.width, size.height},
        {cx - size.width / 2, segment.y + segment.height + gap, size.width, size.height},
        {cx + gap, cy - gap - size.height, size.width, size.height},
        {cx + gap, cy + gap, size.width, size.height},
        {cx - gap - size.width, cy - gap - size.height, size.width, size.height},
        {cx - gap - size.width, cy + gap, size.width, size.height}};
    const int lo_y = std::min(min_y_, std::max(0, canvas_.height - size.height));
    double best_score = 0;
    cv::Rect best;
    for (int k = 0; k < 6; ++k) {
      cv::Rect r = candidates[k];
      const cv::Point wanted = r.tl();
      r.x = std::clamp(r.x, 0, std::max(0, canvas_.width - r.width));
      r.y = std::clamp(r.y, lo_y, std::max(0, canvas_.height - r.height));
      // Prefer the first candidates, little moved to fit, off the segment,
      // the other labels and the arrows.
      double score = k + 2.0 * (std::abs(r.x - wanted.x) + std::abs(r.y - wanted.y)) +
                     0.3 * (r & segment).area();
      for (const cv::Rect& other : placed_) score += 5.0 * (r & other).area();
      for (const auto& [p, q] : lines_) {
        cv::Point a(static_cast<int>(p.x), static_cast<int>(p.y)), b(static_cast<int>(q.x), static_cast<int>(q.y));
        if (cv::clipLine(r, a, b)) score += 1e5;
      }
      if (k == 0 || score < best_score) { best_score = score; best = r; }
    }
    placed_.push_back(best);
    return best;
  }

 private:
  cv::Size canvas_;
  int min_y_;
  std::vector<cv::Rect> placed_;
  std::vector<std::pair<cv::Point2f, cv::Point2f>> lines_;
};

// One panel: frame `f` at `canvas`'s size, with the plan steps in it.
void DrawPanel(cv::Mat& canvas, const TopologicalMap& map, const PlanResult& plan,
               const PlanInfo& info, FrameId f, std::size_t panel, std::size_t panels,
               std::size_t plan_frames) {
  const Frame& frame = map.frames[f.value];
  const double sx = static_cast<double>(canvas.cols) / frame.width;
  const double sy = static_cast<double>(canvas.rows) / frame.height;
  const Style st = vis::StyleFor(canvas.size());
  std::vector<std::size_t> steps;
  for (std::size_t i = 0; i < plan.nodes.size(); ++i)
    if (vis::FrameOfStep(map, plan, i) == f) steps.push_back(i);
  const std::size_t last = plan.nodes.size() - 1;

  for (std::size_t i : steps) {
    const cv::Scalar color = vis::DistinctColor(info.track[i], 0.85, 1.0);
    const cv::Mat mask = vis::SegmentMask(map.segments[plan.nodes[i].value], canvas.size());
    vis::FillMask(canvas, mask, color, 0.45);
    vis::OutlineMask(canvas, mask, color, st.outline + 1, true);
  }
  // Both ends of a cross-session step: the segment's box dashed in the
  // cross-session colour (the legend in panel 0 says so).
  const int dash = std::max(4, static_cast<int>(std::lround(6 * st.unit)));
  auto crosses = [&](std::size_t i) { return info.cross_in[i] || (i < last && info.cross_in[i + 1]); };
  std::size_t entered_from = plan.nodes.size();  // a step reached from another session, if any
  for (std::size_t i : steps) {
    if (info.cross_in[i] && entered_from == plan.nodes.size()) entered_from = i;
    if (!crosses(i)) continue;
    const BoundingBox& b = map.segments[plan.nodes[i].value].bbox;
    const int m = st.outline + 2;
    vis::DrawDashedRect(canvas,
                        cv::Rect(static_cast<int>(b.x * sx) - m, static_cast<int>(b.y * sy) - m,
                                 static_cast<int>(std::ceil(b.width * sx)) + 2 * m,
                                 static_cast<int>(std::ceil(b.height * sy)) + 2 * m),
                        vis::kCrossSessionColor, st.outline + 1, dash);
  }
  std::size_t hops_here = 0;
  std::vector<std::pair<cv::Point2f, cv::Point2f>> arrows;
  for (std::size_t i : steps) {
    if (info.hop[i] == 0) continue;
    ++hops_here;
    arrows.push_back({Scaled(map.nodes[plan.nodes[i - 1].value], sx, sy),
                      Scaled(map.nodes[plan.nodes[i].value], sx, sy)});
    vis::DrawHaloLine(canvas, arrows.back().first, arrows.back().second, cv::Scalar(250, 250, 250),
                      st.outline + 1, true);
  }
  const std::uint32_t session = frame.session;
  std::vector<std::string> caption = {"frame " + std::to_string(f.value)};
  if (map.NumSessions() > 1) caption[0] += " | " + vis::SessionLabel(map, session);
  caption[0] += " | " + StepRanges(steps);
  if (hops_here > 0) caption[0] += " | " + Plural(hops_here, "hop");
  if (entered_from < plan.nodes.size())
    caption[0] += " | cross-session from " + StepSession(map, plan, entered_from - 1);
  if (panel == 0) caption[0] += " | start";
  if (panel + 1 == panels) caption[0] += " | goal";
  std::vector<std::string> summary;
  if (panel == 0) {
    summary.push_back("plan: " + Plural(plan.nodes.size(), "step") + ", " + Plural(info.hops, "hop") +
                      ", " + Plural(info.track.back() + 1, "track") +
                      (info.crossings > 0 ? ", " + Plural(info.crossings, "cross-session step") : "") + " | " +
                      std::to_string(panels) + " of " + Plural(plan_frames, "frame") + " shown");
  }
  // Captions are measured first so that labels stay clear of them.
  const int wrap = canvas.cols - 4 * st.pad;
  LabelPlacer placer(canvas.size(), vis::CaptionHeight(vis::WrapLines(caption, wrap, st).size(), st));
  // Panel 0 of a plan that crosses sessions: the legend entry, the summary's
  // last line(s), framed in the dashes it explains.
  cv::Rect legend;
  if (!summary.empty() && info.crossings > 0) {
    const std::string entry = "dashed: cross-session | " + info.crossed;
    const int h = vis::CaptionHeight(vis::WrapLines({entry}, wrap, st).size(), st);
    legend = cv::Rect(0, canvas.rows - h, canvas.cols, h);
    summary.push_back(entry);
  }
  if (!summary.empty()) {
    const int h = vis::CaptionHeight(vis::WrapLines(summary, wrap, st).size(), st);
    placer.AddObstacle(cv::Rect(0, canvas.rows - h, canvas.cols, h));
  }
  for (const auto& [p, q] : arrows) placer.AddObstacle(p, q);
  for (std::size_t i : steps) {
    const cv::Point2f c = Scaled(map.nodes[plan.nodes[i].value], sx, sy);
    const int r = st.dot_radius + 2;
    placer.AddObstacle(cv::Rect(static_cast<int>(c.x) - r, static_cast<int>(c.y) - r, 2 * r + 1, 2 * r + 1));
  }
  for (std::size_t i : steps) {
    const cv::Point2f c = Scaled(map.nodes[plan.nodes[i].value], sx, sy);
    const cv::Scalar color = vis::DistinctColor(info.track[i], 0.85, 1.0);
    vis::DrawDot(canvas, c, color, st.dot_radius + 1);
    std::string text = "track " + std::to_string(info.track[i]);
    if (i == 0) text = "start, " + text;
    if (i == last) text = "goal, " + text;
    if (info.hop[i] > 0) text += " (hop " + std::to_string(info.hop[i]) + ")";
    if (info.cross_in[i])
      text += " (from " + StepSession(map, plan, i - 1) + ")";
    if (i < last && info.cross_in[i + 1])
      text += " (to " + StepSession(map, plan, i + 1) + ")";
    const BoundingBox& b = map.segments[plan.nodes[i].value].bbox;
    const cv::Rect segment(static_cast<int>(b.x * sx), static_cast<int>(b.y * sy),
                           static_cast<int>(std::ceil(b.width * sx)), static_cast<int>(std::ceil(b.height * sy)));
    const cv::Size size = vis::LabelSize(text, st);
    vis::DrawLabelBox(canvas, text, placer.Place(c, segment, st.dot_radius + 3, size), color, st);
  }
  if (!steps.empty()) {
    const int t = std::max(2, st.outline + 1);
    cv::rectangle(canvas, cv::Rect(0, 0, canvas.cols, canvas.rows),
                  vis::DistinctColor(info.track[steps.back()], 0.85, 1.0), t);
    // A frame reached from another session: its border dashed over the
    // track colour.
    if (entered_from < plan.nodes.size())
      vis::DrawDashedRect(canvas, cv::Rect(0, 0, canvas.cols, canvas.rows), vis::kCrossSessionColor, t, 2 * dash);
  }
  vis::DrawCaption(canvas, caption, st);
  if (!summary.empty()) vis::DrawCaption(canvas, summary, st, false);
  if (legend.area() > 0) vis::DrawDashedRect(canvas, legend, vis::kCrossSessionColor, std::max(1, st.outline), dash);
}

}  // namespace

cv::Mat DrawPlan(const TopologicalMap& map, const PlanResult& plan,
                 const std::vector<cv::Mat>& images, int max_panels) {
  vis::RequireMaxPanels(max_panels, "DrawPlan");
  Require(map.segments.size() == map.nodes.size(), "DrawPlan: map has " +
          std::to_string(map.segments.size()) + " segments for " + std::to_string(map.nodes.size()) + " nodes");
  if (plan.status != PlanResult::Status::kFound || plan.nodes.empty()) return NoPlanImage(map, plan);
  const std::vector<FrameId> frames = PlanFrames(map, plan);
  Require(images.size() == frames.size(), "DrawPlan: images has " + std::to_string(images.size()) +
          " entries but the plan crosses " + std::to_string(frames.size()) + " frames");
  for (FrameId f : frames) vis::CheckedFrame(map, f, "DrawPlan");
  const std::vector<std::size_t> panels = PlanPanels(map, plan, max_panels);
  const PlanInfo info = Analyze(map, plan);

  const Frame& first = map.frames[frames[0].value];
  cv::Size panel(first.width, first.height);
  if (panel.width > kPlanMaxPanelWidth) {
    panel = {kPlanMaxPanelWidth, std::max(1, static_cast<int>(std::lround(
                                                 static_cast<double>(first.height) * kPlanMaxPanelWidth / first.width)))};
  }
  const int count = static_cast<int>(panels.size());
  const int cols = std::min(kPlanMaxColumns, count), rows = (count + cols - 1) / cols;
  cv::Mat out(rows * panel.height + (rows - 1) * kPlanPanelGap,
              cols * panel.width + (cols - 1) * kPlanPanelGap, CV_8UC3, cv::Scalar(30, 30, 30));
  for (int p = 0; p < count; ++p) {
    const std::size_t k = panels[p];
    const Frame& f = map.frames[frames[k].value];
    cv::Mat canvas = vis::PrepareImage(images[k], {f.width, f.height}, "DrawPlan (images[" + std::to_string(k) + "])");
    if (canvas.size() != panel) cv::resize(canvas, canvas, panel, 0, 0, cv::INTER_AREA);
    DrawPanel(canvas, map, plan, info, frames[k], p, panels.size(), frames.size());
    const int r = p / cols, c = p % cols;
    canvas.copyTo(out(cv::Rect(c * (panel.width + kPlanPanelGap), r * (panel.height + kPlanPanelGap),
                               panel.width, panel.height)));
  }
  return out;
}

}  // namespace robohop
