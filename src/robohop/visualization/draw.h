// Figures as images (CV_8UC3 BGR), written as PNG by WriteImage (core/image_io.h).
//
// Inputs are checked: a frame or node id outside the map, or an image list
// that does not match the plan, throws robohop::Error naming the argument.
// Images of another size than their frame are resized to it; an empty image
// stands for a mid-gray one; 1- and 4-channel 8-bit images are converted.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/image_io.h"
#include "robohop/core/map.h"
#include "robohop/planning/planner.h"

namespace robohop {

// DrawPlan layout: panels are separated by kPlanPanelGap pixels, and are the
// size of the first plan frame, scaled down to at most kPlanMaxPanelWidth
// pixels wide (aspect kept).
inline constexpr int kPlanPanelGap = 4;
inline constexpr int kPlanMaxPanelWidth = 640;
inline constexpr int kPlanMaxColumns = 4;

// `image` is the frame's image at the map's frame size (see LoadFrameImage).
// (a) Segments filled in distinct translucent colours (golden-angle hues,
// larger segments below smaller ones) with outlines, their centroids as dots,
// and the frame's intra edges (both endpoints in the frame) as lines, with a
// caption. Output: the frame's size. O(segments * W * H).
cv::Mat DrawFrame(const TopologicalMap& map, FrameId frame, const cv::Mat& image);

// (b) Two frames side by side (a left, b right; width = width_a + width_b,
// height = max of the heights) with their inter and cross-session edges
// drawn as lines between centroids, coloured by similarity from red (lowest
// drawn) to green (highest drawn), matched segments filled in a colour per
// match on both sides, and a caption counting the links of each kind by name
// ("2 inter edges", "3 cross-session edges") with the similarity range.
cv::Mat DrawMatches(const TopologicalMap& map, FrameId a, const cv::Mat& image_a, FrameId b,
                    const cv::Mat& image_b);

// (c) A plan as in the paper's figures: a grid (at most kPlanMaxColumns
// columns, rows = ceil(panels / columns)) of the frames the plan crosses
// (at most `max_panels`, chosen by PlanPanels), with in each panel the
// chosen segment(s) outlined and filled in the colour of their segment track
// (the same colour and a "track k" label in every panel the track crosses),
// centroids marked, hops (intra steps) as arrows from the earlier to the
// later segment, and a caption with the frame index and plan step range.
// On a map of several sessions (issue 26) the caption names the frame's
// session; a cross-session step (frames of two sessions) is marked in
// magenta dashes: a box around both its segments, the border of the panel
// it reaches ("cross-session from S" in its caption, "(from S)" / "(to S)"
// on the labels), and a legend entry above panel 0's summary naming the
// session pairs crossed, which counts the cross-session steps.
// `images[i]` is the image of frame PlanFrames(map, plan)[i]. A plan that
// was not found gives one gray panel saying so. Throws robohop::Error when
// max_panels < 1, a plan node is out of range, or images.size() differs from
// the number of plan frames.
cv::Mat DrawPlan(const TopologicalMap& map, const PlanResult& plan,
                 const std::vector<cv::Mat>& images, int max_panels = 12);

// The distinct frames a plan crosses, in order of first visit. Throws
// robohop::Error on a node id outside the map. O(plan length).
std::vector<FrameId> PlanFrames(const TopologicalMap& map, const PlanResult& plan);

// Which of PlanFrames(map, plan) DrawPlan shows, as increasing indices into
// that list: all of them when they fit in `max_panels`, else the first and
// the last, then both frames of each cross-session step, then frames where
// the plan hops, then evenly spaced others.
// Throws robohop::Error when max_panels < 1.
std::vector<std::size_t> PlanPanels(const TopologicalMap& map, const PlanResult& plan,
                                    int max_panels);

// Reads frame's source image resized to the frame's size with INTER_AREA:
// an image file (ReadImage), or for a frame of `map --bag` (its source_path
// "BAG:TOPIC#INDEX@STAMP", see core/bag.h) the message read back from the
// bag. When it cannot be had (no source path: a generated frame; the file or
// bag missing or unreadable) it is a mid-gray (128) image of the frame's size
// that says why in white text (when the frame is at least 120 x 40; not for
// generated frames), and `*gap` (if given) says why; else `*gap` is empty.
// Throws robohop::Error on a frame id outside the map or a frame with no size.
cv::Mat LoadFrameImage(const TopologicalMap& map, FrameId frame, std::string* gap = nullptr);


}  // namespace robohop
