// Internal: the libtorch backend as a plugin (librobohop_torch.so, loaded by
// torch_loader.cc on first use, see core/plugin.h). Its entry points live
// in namespace torch_backend, inside the plugin only; the plugin exports a
// single C function returning their table. The ABI is robohop's own C++
// (the plugin is built with robohop, by the same compiler).
#pragma once

#include <memory>
#include <string>

#include "robohop/core/device.h"
#include "robohop/description/describer.h"
#include "robohop/models/sam_segmenter.h"
#include "robohop/queries/text_encoder.h"
#include "robohop/segmentation/segmenter.h"

namespace robohop::models {

// Bumped whenever TorchPluginApi or a type crossing it changes.
inline constexpr int kTorchPluginAbi = 2;

struct TorchPluginApi {
  int abi = kTorchPluginAbi;
  bool (*cuda_available)() = nullptr;
  void (*check_device)(Device device, const std::string& option) = nullptr;
  std::unique_ptr<SamGenerator> (*create_sam_generator)(const SegmenterOptions&) = nullptr;
  std::unique_ptr<Segmenter> (*create_sam_segmenter)(const SegmenterOptions&) = nullptr;
  std::unique_ptr<Segmenter> (*create_fastsam_segmenter)(const SegmenterOptions&) = nullptr;
  std::unique_ptr<Describer> (*create_dino_describer)(const DescriberOptions&) = nullptr;
  std::unique_ptr<Describer> (*create_clip_describer)(const DescriberOptions&) = nullptr;
  std::unique_ptr<TextEncoder> (*create_clip_text_encoder)(const std::string& model_dir, Device device) = nullptr;
};

namespace torch_backend {
bool CudaAvailable();
void CheckDevice(Device device, const std::string& option);
std::unique_ptr<SamGenerator> CreateSamGenerator(const SegmenterOptions& options);
std::unique_ptr<Segmenter> CreateSamSegmenter(const SegmenterOptions& options);
std::unique_ptr<Segmenter> CreateFastSamSegmenter(const SegmenterOptions& options);
std::unique_ptr<Describer> CreateDinoDescriber(const DescriberOptions& options);
std::unique_ptr<Describer> CreateClipDescriber(const DescriberOptions& options);
std::unique_ptr<TextEncoder> CreateClipTextEncoder(const std::string& model_dir, Device device);
}  // namespace torch_backend

}  // namespace robohop::models

extern "C" const robohop::models::TorchPluginApi* robohop_torch_plugin_api();
