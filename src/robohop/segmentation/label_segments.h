// Conversion of a dense label image into segments (one RLE mask per label).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/types.h"

namespace robohop {

// One Segment per label value 0..max(labels) that occurs in `labels`
// (CV_32SC1; negative values mean "no segment"), ordered by label value;
// labels that do not occur give no segment. Masks are exactly
// EncodeMask(labels == l). O(H*W + total runs); throws robohop::Error when
// `labels` is not CV_32SC1 or is empty.
std::vector<Segment> SegmentsFromLabels(const cv::Mat& labels);

// The inverse for non-overlapping segments: a CV_32SC1 image holding, at each
// pixel, the index of the last segment whose mask covers it, or -1. All masks
// must be height x width (throws robohop::Error otherwise). O(H*W + runs).
cv::Mat LabelsFromSegments(const std::vector<Segment>& segments, int height, int width);

}  // namespace robohop
