// libtorch runtime: device selection, TorchScript loading, forward calls,
// shape checks and image -> tensor conversion (torch_internal.h).
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <torch/cuda.h>
#include <torch/script.h>

#include "robohop/core/error.h"
#include "robohop/models/runtime.h"
#include "robohop/models/torch_internal.h"
#include "robohop/models/torch_plugin.h"

namespace robohop::models {
namespace torch_backend {

bool CudaAvailable() {
  try {
    return torch::cuda::is_available();
  } catch (const std::exception&) {
    return false;
  }
}

void CheckDevice(Device device, const std::string& option) {
  Require(device != Device::kCuda || CudaAvailable(),
          option + " cuda: no CUDA device is available to libtorch (this libtorch was built "
                   "without CUDA or no GPU/driver is present); use " +
              option + " cpu, or build against a CUDA libtorch with -DCMAKE_PREFIX_PATH");
}

}  // namespace torch_backend

namespace internal {

torch::Device ResolveDevice(Device device) {
  torch_backend::CheckDevice(device, "--device");
  switch (device) {
    case Device::kCuda:
      return torch::Device(torch::kCUDA);
    case Device::kCpu:
      break;
  }
  return torch::Device(torch::kCPU);
}

torch::jit::Module LoadScript(const ModelFolder& folder, const std::string& role,
                              torch::Device device) {
  const std::string& path = folder.File(role);
  try {
    torch::jit::Module module = torch::jit::load(path, device);
    module.eval();
    return module;
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    throw Error(path + " (" + role + " of model folder " + folder.dir +
                ") is not a loadable TorchScript file: " + what.substr(0, 300));
  }
}

torch::jit::IValue Forward(torch::jit::Module& module, std::vector<torch::jit::IValue> inputs) {
  torch::InferenceMode guard;
  try {
    return module.forward(std::move(inputs));
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    throw Error("model forward failed: " + what.substr(0, 400));
  }
}

namespace {
std::string ShapeText(c10::IntArrayRef sizes) {
  std::ostringstream out;
  out << "[";
  for (size_t i = 0; i < sizes.size(); ++i) out << (i ? ", " : "") << sizes[i];
  out << "]";
  return out.str();
}
std::string ShapeText(const std::vector<int64_t>& sizes) {
  std::ostringstream out;
  out << "[";
  for (size_t i = 0; i < sizes.size(); ++i) {
    out << (i ? ", " : "");
    if (sizes[i] < 0) out << "*"; else out << sizes[i];
  }
  out << "]";
  return out.str();
}
}  // namespace

void CheckShape(const torch::Tensor& t, const std::vector<int64_t>& expected,
                const ModelFolder& folder, const std::string& what) {
  bool ok = t.dim() == static_cast<int64_t>(expected.size());
  for (size_t i = 0; ok && i < expected.size(); ++i)
    ok = expected[i] < 0 || t.size(static_cast<int64_t>(i)) == expected[i];
  Require(ok, folder.dir + ": " + what + " has shape " + ShapeText(t.sizes()) + ", expected " +
                  ShapeText(expected));
}

torch::Tensor ImageToTensor(const cv::Mat& bgr, const ModelFolder& folder, torch::Device device) {
  Require(!bgr.empty() && bgr.type() == CV_8UC3, "ImageToTensor: expected a BGR 8-bit image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  if (!rgb.isContinuous()) rgb = rgb.clone();
  torch::Tensor t = torch::from_blob(rgb.data, {rgb.rows, rgb.cols, 3}, torch::kUInt8)
                        .permute({2, 0, 1})
                        .to(torch::kFloat32);
  torch::Tensor mean = torch::tensor({folder.pixel_mean[0], folder.pixel_mean[1],
                                      folder.pixel_mean[2]}).view({3, 1, 1});
  torch::Tensor stdv = torch::tensor({folder.pixel_std[0], folder.pixel_std[1],
                                      folder.pixel_std[2]}).view({3, 1, 1});
  t = ((t - mean) / stdv).unsqueeze(0).contiguous();
  return t.to(device);
}

}  // namespace internal
}  // namespace robohop::models
