// The devices a model runs on, declared once (issue 25): every options
// struct and command with a device holds a Device, and the front ends take
// its names ("cpu", "cuda"), derived from kDeviceNames (core/fields.h). The
// models module turns it into a torch::Device and checks that it is usable.
#pragma once

#include <span>

#include "robohop/core/fields.h"

namespace robohop {

enum class Device { kCpu, kCuda };
inline constexpr fields::EnumName<Device> kDeviceNames[] = {{Device::kCpu, "cpu"}, {Device::kCuda, "cuda"}};
constexpr std::span<const fields::EnumName<Device>> EnumNames(Device) { return kDeviceNames; }

}  // namespace robohop
