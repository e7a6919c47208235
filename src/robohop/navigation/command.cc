#include "robohop/navigation/command.h"

namespace robohop::navigation {

const char* ControlStateName(ControlState state) {
  switch (state) {
    case ControlState::kLost: return "lost";
    case ControlState::kTrack: return "track";
    case ControlState::kHop: return "hop";
    case ControlState::kSearch: return "search";
    case ControlState::kMove: return "move";
    case ControlState::kDone: return "done";
    case ControlState::kFailed: return "failed";
    case ControlState::kStopped: return "stopped";
    case ControlState::kIdle: return "idle";
  }
  return "unknown";
}

}  // namespace robohop::navigation
