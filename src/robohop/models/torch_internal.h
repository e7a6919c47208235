// libtorch helpers shared by the model .cc files of this module. Include
// only from .cc files compiled when ROBOHOP_TORCH_ENABLED; never from a
// public header.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/script.h>

#include "robohop/core/device.h"
#include "robohop/models/model_folder.h"

namespace robohop::models::internal {

// Device -> torch::Device (CheckDevice first).
torch::Device ResolveDevice(Device device);

// Loads the TorchScript file of `role`, in eval mode, on `device`. Throws
// robohop::Error naming the file when it is not TorchScript.
torch::jit::Module LoadScript(const ModelFolder& folder, const std::string& role,
                              torch::Device device);

// Runs module.forward(inputs) under torch::NoGradGuard (InferenceMode).
torch::jit::IValue Forward(torch::jit::Module& module, std::vector<torch::jit::IValue> inputs);

// Throws robohop::Error "<folder>: <what> has shape [..], expected [..]"
// unless `t` has `expected` sizes (-1 = any).
void CheckShape(const torch::Tensor& t, const std::vector<int64_t>& expected,
                const ModelFolder& folder, const std::string& what);

// BGR 8-bit image -> float tensor 1x3xHxW, RGB, (x - mean) / std with the
// folder's pixel statistics (0..255 scale), on `device`.
torch::Tensor ImageToTensor(const cv::Mat& bgr, const ModelFolder& folder, torch::Device device);

}  // namespace robohop::models::internal
