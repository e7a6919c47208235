// Figures as images (CV_8UC3 BGR), written as PNG by WritePng.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/map.h"
#include "robohop/planning/planner.h"

namespace robohop {

// `image` is the frame's image at the map's frame size (see LoadFrameImage).
// (a) Segments filled in distinct translucent colours with outlines, their
// centroids as dots, and the frame's intra edges as lines.
cv::Mat DrawFrame(const TopologicalMap& map, FrameId frame, const cv::Mat& image);

// (b) Two frames side by side with their inter edges drawn as lines between
// centroids, coloured by similarity.
cv::Mat DrawMatches(const TopologicalMap& map, FrameId a, const cv::Mat& image_a, FrameId b,
                    const cv::Mat& image_b);

// (c) A plan as in the paper's figures: a grid of the frames the plan crosses
// (at most `max_panels`, evenly subsampled, always the first and last), the
// chosen segment outlined and filled in each, its centroid marked, hops
// (intra edges) as arrows from the previous to the next segment, and a
// caption with frame index and step. `images[i]` is the image of frame
// plan-frame i (as returned by PlanFrames).
cv::Mat DrawPlan(const TopologicalMap& map, const PlanResult& plan,
                 const std::vector<cv::Mat>& images, int max_panels = 12);

// The distinct frames a plan crosses, in order.
std::vector<FrameId> PlanFrames(const TopologicalMap& map, const PlanResult& plan);

// Reads frame's source image resized to the frame's size; a gray image when
// the source is missing or generated.
cv::Mat LoadFrameImage(const TopologicalMap& map, FrameId frame);

// Writes a PNG; throws robohop::Error naming the file on failure.
void WritePng(const std::string& path, const cv::Mat& image);

}  // namespace robohop
