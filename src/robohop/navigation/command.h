// The per-frame output of a navigation controller: a unicycle
// command (v forward in m/s, omega counter-clockwise in rad/s, so a target
// right of the image centre gives omega < 0) and the state and matches
// behind it, for logging and drawing.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "robohop/core/ids.h"

namespace robohop::navigation {

enum class ControlState {
  kLost,    // discrete: the plan node is not seen; rotating in place to search
  kTrack,   // discrete: servoing on the plan node's best match
  kHop,     // discrete: the plan node was reached; moving on to the next one
  kSearch,  // continuous: at most one segment matched; rotating to search
  kMove,    // continuous: moving on the path-length weighted offset
  kDone,    // the goal was reached; v = omega = 0 from now on
  kFailed,  // the bounded search ran out; v = omega = 0 from now on
  kStopped, // Navigator: stopped on request; v = omega = 0
  kIdle,    // Navigator: no goal set; v = omega = 0
};

const char* ControlStateName(ControlState state);  // "lost", "track", ...

// One observed segment matched to a map node.
struct SegmentMatch {
  std::uint32_t segment = 0;  // index in the observation
  NodeId node;                // map node
  float similarity = 0.f;
  int path_length = -1;       // hops to the goal (continuous mode), -1 unknown
  double weight = 0;          // its weight in omega (continuous mode)
  double offset = 0;          // normalized horizontal offset, [-1, 1]
  int track_steps = -1;       // inter-image edges left on that path (continuous), -1 unknown
};

struct Command {
  double v = 0;      // m/s
  double omega = 0;  // rad/s, counter-clockwise (left) positive
  ControlState state = ControlState::kLost;
  std::vector<SegmentMatch> matches;     // matches used for this command
  std::optional<NodeId> target;          // discrete: the plan node tracked
  std::size_t plan_step = 0;             // discrete: index of target in the plan
  std::optional<FrameId> localized_frame;  // continuous: the voted map frame
  double area_ratio = 0;                 // discrete: tracked / reference area
  int min_path_length = -1;              // continuous: over the matches, -1 none
};

}  // namespace robohop::navigation
