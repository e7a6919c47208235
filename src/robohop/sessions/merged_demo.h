// Test fixture shared by the modules whose tests drive a map of two
// sessions (planning, navigation): the demo sequence's frames 0-4 and 3-7
// mapped apart and merged by MergeMaps (sessions 0 and 1, linked by
// cross-session edges). Built into robohop_sessions_testing, which only
// test executables link.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/map.h"
#include "robohop/mapping/map_builder.h"

namespace robohop::sessions {

struct MergedDemo {
  std::vector<cv::Mat> images;  // the 8 demo images, in order
  MapBuildOptions build;        // what both sessions were built with
  TopologicalMap map;           // session 0: images 0-4, session 1: images 3-7
};

MergedDemo MakeMergedDemo();

}  // namespace robohop::sessions
