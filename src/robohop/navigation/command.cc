#include "robohop/navigation/command.h"

namespace robohop::nav {

const char* ControlStateName(ControlState state) {
  switch (state) {
    case ControlState::kLost: return "lost";
    case ControlState::kTrack: return "track";
    case ControlState::kHop: return "hop";
    case ControlState::kSearch: return "search";
    case ControlState::kMove: return "move";
    case ControlState::kDone: return "done";
    case ControlState::kFailed: return "failed";
  }
  return "unknown";
}

}  // namespace robohop::nav
