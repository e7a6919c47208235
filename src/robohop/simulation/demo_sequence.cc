#include "robohop/simulation/demo_sequence.h"

#include "robohop/core/error.h"
#include "robohop/simulation/demo_scene.h"

namespace robohop::simulation {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

void RequireValid(const DemoSequenceOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw Error("DemoSequenceOptions: " + error);
}

// Renders every frame's image or (instance_masks) its instance-id mask.
std::vector<cv::Mat> RenderFrames(const DemoSequenceOptions& options, bool instance_masks) {
  RequireValid(options);
  const simulation::demo::Scene scene = simulation::demo::MakeScene(options);
  std::vector<cv::Mat> out(options.frames);
  for (int i = 0; i < options.frames; ++i) {
    cv::Mat* image = instance_masks ? nullptr : &out[i];
    cv::Mat* mask = instance_masks ? &out[i] : nullptr;
    simulation::demo::RenderFrame(scene, simulation::demo::MakeCamera(options, i), image, mask);
  }
  return out;
}

}  // namespace

bool DemoSequenceOptions::IsValid(std::string* error) const {
  if (!fields::CheckRanges(*this, error)) return false;
  const double pixels = static_cast<double>(frames) * width * height;
  if (pixels > 1e9) {
    return Fail(error, "frames * width * height must be <= 1e9 pixels, got " +
                           std::to_string(static_cast<long long>(pixels)));
  }
  return true;
}

std::vector<cv::Mat> RenderDemoSequence(const DemoSequenceOptions& options) {
  return RenderFrames(options, /*instance_masks=*/false);
}

std::vector<cv::Mat> RenderDemoInstanceMasks(const DemoSequenceOptions& options) {
  return RenderFrames(options, /*instance_masks=*/true);
}

}  // namespace robohop::simulation
