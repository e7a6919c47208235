// Whether this build has the libtorch backend, and device selection.
// Torch-free header.
#pragma once

#include <string>

#include "robohop/core/device.h"

namespace robohop::models {

// True when robohop was built with ROBOHOP_WITH_TORCH (libtorch found).
bool TorchEnabled();
// True when libtorch reports a usable CUDA device.
bool CudaAvailable();
// Throws robohop::Error unless `device` is usable (naming the option, and
// saying how to enable libtorch / that CUDA is absent). `option` names the
// flag, e.g. "--device".
void CheckDevice(Device device, const std::string& option = "--device");
// The message model commands give in a build without libtorch.
std::string TorchDisabledMessage();

}  // namespace robohop::models
