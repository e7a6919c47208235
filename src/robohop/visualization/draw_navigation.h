// The Navigator's view of one frame, for `navigate --record` and the ROS
// node's annotated image topic: matched segments filled by their path
// length to the goal (green near, red far), their centroids, matches on a
// goal node ringed, and the state and command written on top.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/ids.h"
#include "robohop/navigation/command.h"
#include "robohop/navigation/observation.h"

namespace robohop {

// `bgr` is the frame the observation was made from (processing size);
// `max_path_length` scales the colours (the goal field's largest finite
// length); `goals` are the goal nodes. Returns a new BGR image.
cv::Mat DrawNavigationFrame(const cv::Mat& bgr, const navigation::Observation& observation, const navigation::Command& command,
                            int max_path_length, const std::vector<NodeId>& goals = {});

}  // namespace robohop
