// Pure-rotation navigation on real images: an
// equirectangular panorama is the world and the robot only turns, seeing
// perspective views (pano/pano.h). A full turn is mapped (N views, the last
// associated with the first); each trial picks a goal segment (the node of
// a random map frame nearest its centre column, an object of at least 1% of
// the image when there is one, else any node that is not stuff) and a
// random start heading,
// and runs a controller whose omega turns the heading (heading -= omega dt,
// omega > 0 turns left, towards smaller longitudes) until it says done or
// the step budget ends. Success: the goal segment's true direction (its map
// centroid seen through its map view) is within `tolerance` * width of the
// image centre at that moment.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/fields.h"
#include "robohop/mapping/map_builder.h"
#include "robohop/navigation/navigator.h"
#include "robohop/pano/pano.h"

namespace robohop {

// See LargestSegmentTrack.
struct TrackExtent {
  std::size_t nodes = 0, frames = 0;
};

struct YawEvalOptions {
  PanoSplitOptions split;  // the mapping turn (defaults below: 36 views, 90 deg)
  MapBuildOptions build;   // classical pipeline; graph.close_loop is forced on
  // Aggregation layers for map and views, and the large segments ("stuff")
  // left out of the path lengths.
  navigation::NavigationMapOptions navigation_map;
  int trials = 20;         // per mode, [1, 100000]
  std::uint32_t seed = 1;
  std::vector<navigation::ControllerMode> modes = {navigation::ControllerMode::kContinuous,
                                                   navigation::ControllerMode::kDiscrete};
  int max_steps = 100;     // [1, 100000]
  double dt = 0.2;         // seconds per step, (0, 10]
  double tolerance = 0.05; // of the image width, (0, 0.5]
  bool trace = false;      // keep every step of every trial (YawTrial::trace)
  // The controllers (mode set per trial); pure-rotation settings below.
  navigation::NavigatorOptions navigator;
  YawEvalOptions();
  // The fields, once (core/fields.h); eval yaw's --trials, --seed,
  // --max-steps, --dt, --tolerance, --trace and --mode (the alias; a comma
  // list) derive from it. The nested options are not listed: eval yaw
  // derives `navigator`, `navigation_map` and `split` (PanoSplitOptions'
  // declaration: --frames, --fov-deg, --width, ...) on their own, unprefixed,
  // and sets `build`'s keypoint fields alone.
  template <class V>
  void Describe(V& v) {
    using fields::In, fields::OpenClosed;
    v(trials, {.name = "trials", .range = In(1, 100000), .doc = "trials per mode"});
    v(seed, {.name = "seed", .doc = "seed of the goals and start headings"});
    v(max_steps, {.name = "max_steps", .range = In(1, 100000), .unit = "steps", .doc = "step budget per trial"});
    v(dt, {.name = "dt", .range = OpenClosed(0, 10), .unit = "s", .doc = "seconds per step"});
    v(tolerance, {.name = "tolerance", .range = OpenClosed(0, 0.5), .unit = "of the image width",
                  .doc = "success: the goal within this fraction of the width of the centre"});
    v(trace, {.name = "trace", .doc = "JSON: every step of every trial (heading, state, matches, false matches)"});
    v(modes, {.name = "modes", .doc = "controllers to evaluate, each trial set for each", .alias = "mode"});
  }
  // split's, build's and navigation_map's checks, the declared ranges (each
  // mode a ControllerMode), then: at least two views in the split (a turn
  // needs two), modes not empty; navigator valid.
  bool IsValid(std::string* error) const;
};

struct YawTrial {
  navigation::ControllerMode mode = navigation::ControllerMode::kContinuous;
  double start_heading_deg = 0;
  double final_heading_deg = 0;
  std::uint32_t goal_frame = 0;
  std::uint32_t goal_node = 0;
  double goal_lon_deg = 0;   // the goal segment's true direction
  int steps = 0;
  std::string final_state;   // controller state at the end
  double final_offset_px = 0;  // goal direction minus image centre (x)
  bool success = false;
  struct Step {
    double heading_deg = 0, omega = 0;
    std::string state;
    int matches = 0, min_path_length = -1;
    double goal_offset_px = 0;  // true goal direction minus centre, 1e9 if behind
    // The command's matches whose observed segment lies more than 10% of the
    // width from where its map node truly is in this view (false matches).
    int false_matches = 0;
    int target_node = -1;     // discrete: the plan node tracked, -1 none
    int localized_frame = -1; // continuous: the voted map frame, -1 none
  };
  std::vector<Step> trace;  // with YawEvalOptions::trace
};

struct YawEvalResult {
  std::size_t map_frames = 0, map_nodes = 0, map_edges = 0;
  TrackExtent largest_track;  // of the planning graph (LargestSegmentTrack)
  double success_rate = 0;  // over all trials of all modes
  std::vector<std::pair<navigation::ControllerMode, double>> success_rate_per_mode;
  std::vector<YawTrial> trials;
  double seconds = 0;
};

// The largest set of nodes joined by inter-image edges of `graph` (inter
// and, on a merged map, cross-session: a segment track with its merges;
// these edges cost nothing in planning, so every node of it is as near the
// goal as any other): its node count and
// the number of frames it spans. A segment seen in a pure-rotation turn
// spans at most the frames whose views overlap, so a longer track is made
// of false associations. O(edges + nodes log nodes).
TrackExtent LargestSegmentTrack(const TopologicalMap& graph);

// The goal node a trial picks in `frame`: the node nearest the frame's
// centre column among those of at least 1% of the image that are not
// `stuff` (one flag per node, NavigationMap::stuff()); else among all that
// are not stuff (object-poor scenes: a small rock rather than the sky);
// else any node. Throws robohop::Error when the flags' size differs from
// the node count or the frame is out of range or has no nodes.
NodeId YawGoalNode(const TopologicalMap& map, const std::vector<bool>& stuff, FrameId frame);

// Throws robohop::Error on invalid options or an empty panorama.
YawEvalResult EvaluateYaw(const cv::Mat& panorama_bgr, const YawEvalOptions& options);

}  // namespace robohop
