// Internal to the visualization module: colours, sizes and drawing
// primitives shared by the figures.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/map.h"
#include "robohop/planning/planner.h"

namespace robohop::vis {

// BGR colour from HSV (hue in degrees, s and v in [0, 1]).
cv::Scalar HsvColor(double hue_deg, double s = 0.8, double v = 0.95);
// The k-th of a sequence of distinct colours (golden-angle hues).
cv::Scalar DistinctColor(std::size_t k, double s = 0.8, double v = 0.95);
// Red (t = 0) through yellow to green (t = 1).
cv::Scalar RedToGreen(double t);
// Black or white, whichever reads better on `background`.
cv::Scalar TextColorOn(const cv::Scalar& background);

// Cross-session links and plan steps (issue 26): pure magenta, which no
// track colour (DistinctColor at s < 1) nor the red-to-green scale takes,
// drawn dashed.
inline const cv::Scalar kCrossSessionColor(255, 0, 255);  // BGR
// How many links join two frames, each kind by name: "2 inter edges",
// "3 cross-session edges", "1 inter edge, 2 cross-session edges" (kinds
// with none left out; "0 inter edges" when there are none at all).
std::string LinkCountText(std::size_t inter, std::size_t cross_session);
// A session as the figures name it: its name, else "session S".
std::string SessionLabel(const TopologicalMap& map, std::uint32_t session);
// The outline of `box` in dashes of `color` (`dash` px on, `dash` * 2 / 3
// off), `thickness` px inward, not anti-aliased; clipped to the canvas.
void DrawDashedRect(cv::Mat& canvas, const cv::Rect& box, const cv::Scalar& color, int thickness, int dash);

// Sizes that scale with the canvas (line widths, radii, font).
struct Style {
  double unit = 1;        // 1 for a ~270 px high canvas
  double font_scale = 0.45;
  int outline = 1;        // px
  int dot_radius = 3;     // px
  int pad = 3;            // px around text
};
Style StyleFor(const cv::Size& canvas);

// The map checks DrawFrame & co. share; `what` names the caller.
const Frame& CheckedFrame(const TopologicalMap& map, FrameId frame, const std::string& what);
// `image` as CV_8UC3 of `size` (gray when empty, resized when another size,
// channels converted); throws robohop::Error on other depths.
cv::Mat PrepareImage(const cv::Mat& image, const cv::Size& size, const std::string& what);
// The segment's mask as CV_8U 0/255 of `size` (nearest-neighbour scaled).
cv::Mat SegmentMask(const Segment& segment, const cv::Size& size);

// Blends `color` into `canvas` inside `mask` with opacity `alpha`.
void FillMask(cv::Mat& canvas, const cv::Mat& mask, const cv::Scalar& color, double alpha);
// Draws the mask's outer contours; with `halo`, a dark line below first.
void OutlineMask(cv::Mat& canvas, const cv::Mat& mask, const cv::Scalar& color, int thickness,
                 bool halo);
// A filled dot with a dark rim.
void DrawDot(cv::Mat& canvas, cv::Point2f p, const cv::Scalar& color, int radius);
// A line (or arrow) with a dark halo, anti-aliased.
void DrawHaloLine(cv::Mat& canvas, cv::Point2f p, cv::Point2f q, const cv::Scalar& color,
                  int thickness, bool arrow = false);
// A strip of translucent dark background across the canvas with lines of
// text (wrapped to the width), at the top (or bottom). Returns the strip
// height.
int DrawCaption(cv::Mat& canvas, const std::vector<std::string>& lines, const Style& style,
                bool top = true);
// `lines` broken after " | " or ", " so that each fits in `width` pixels.
std::vector<std::string> WrapLines(const std::vector<std::string>& lines, int width,
                                   const Style& style);
// Height of the strip DrawCaption draws for `lines` (already wrapped) lines.
int CaptionHeight(std::size_t lines, const Style& style);
// Size of the box DrawLabelBox draws for `text`.
cv::Size LabelSize(const std::string& text, const Style& style);
// A small label: `text` in a box filled with `background` (dark rim) at
// `box` (of LabelSize), clamped inside the canvas.
void DrawLabelBox(cv::Mat& canvas, const std::string& text, cv::Rect box,
                  const cv::Scalar& background, const Style& style);
// Width and height of a text line at `style`.
cv::Size TextSize(const std::string& text, const Style& style, int* baseline = nullptr);

// Plan steps (nodes are assumed checked by PlanFrames): the frame of step
// i, and whether step i hops (stays in the frame of step i - 1, i.e. follows
// an intra edge; each hop starts a new segment track).
FrameId FrameOfStep(const TopologicalMap& map, const PlanResult& plan, std::size_t i);
bool IsHop(const TopologicalMap& map, const PlanResult& plan, std::size_t i);
// Whether step i (i >= 1) crosses sessions: its frame is of another session
// than step i - 1's (the planner types that step kCrossSession).
bool IsCrossSession(const TopologicalMap& map, const PlanResult& plan, std::size_t i);
// Throws robohop::Error naming `what` when max_panels < 1.
void RequireMaxPanels(int max_panels, const std::string& what);

}  // namespace robohop::vis
