// The one symbol librobohop_torch.so exports (torch_plugin.h).
#include "robohop/models/torch_plugin.h"

extern "C" __attribute__((visibility("default"))) const robohop::models::TorchPluginApi*
robohop_torch_plugin_api() {
  namespace tb = robohop::models::torch_backend;
  static const robohop::models::TorchPluginApi api{
      robohop::models::kTorchPluginAbi, &tb::CudaAvailable,        &tb::CheckDevice,
      &tb::CreateSamGenerator,          &tb::CreateSamSegmenter,   &tb::CreateFastSamSegmenter,
      &tb::CreateDinoDescriber,         &tb::CreateClipDescriber,  &tb::CreateClipTextEncoder};
  return &api;
}
