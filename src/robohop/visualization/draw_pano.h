// A plan drawn wrapped around the panorama its frames were cut from (RoboHop
// Fig. "segment-level plans ... panoramic pure rotation"): each chosen
// segment projected back onto the panorama and outlined in its frame's
// colour, the frames' fields of view as dashed outlines in the same colours,
// and the path edges as lines between the segments' centroids, wrapping
// around at the seam.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/map.h"
#include "robohop/pano/pano.h"
#include "robohop/planning/planner.h"

namespace robohop {

// Output width at least this (the panorama is scaled up to it, aspect kept).
inline constexpr int kPanoPlanMinWidth = 1600;

// `views[f]` is the view map frame f was rendered from (PanoSplit::views);
// node masks and centroids (at the map's frame size) are scaled to the
// view's size and projected back with the inverse mapping. `panorama` is
// the equirectangular image (8-bit, 1/3/4 channels). Frames are coloured in
// the order the plan first visits them (the colours of DrawPlan's distinct
// palette); intra-image hops are arrows, inter-image steps thin lines; the
// start and the goal are labelled; `title` (e.g. the mode) and a summary go
// in a caption at the top. A plan that was not found gives the panorama
// with a caption saying so. Throws robohop::Error when views.size() differs
// from the map's frame count, a plan node is out of range or the panorama
// is empty. O(plan frames * output pixels).
cv::Mat DrawPanoPlan(const TopologicalMap& map, const PlanResult& plan, const cv::Mat& panorama,
                     const std::vector<PanoView>& views, const std::string& title = "");

}  // namespace robohop
