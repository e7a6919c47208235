// Runtime in a build without libtorch: nothing runs, and every entry point
// says how to enable the backend.
#include "robohop/core/error.h"
#include "robohop/models/runtime.h"

namespace robohop::models {

bool TorchEnabled() { return false; }
bool CudaAvailable() { return false; }

std::string TorchDisabledMessage() {
  return "robohop was built without libtorch: install libtorch-dev (Debian) or pass "
         "-DCMAKE_PREFIX_PATH=/path/to/libtorch, and reconfigure with -DROBOHOP_WITH_TORCH=ON";
}

void CheckDevice(const std::string& device, const std::string& option) {
  Require(device == "cpu" || device == "cuda",
          option + " must be 'cpu' or 'cuda', got '" + device + "'");
  throw Error(TorchDisabledMessage());
}

}  // namespace robohop::models
