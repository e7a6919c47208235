// The models module's public entry points (runtime.h, segmenters.h,
// describers.h, clip_text_encoder.h, sam_segmenter.h) forwarded to the
// libtorch plugin, loaded on the first call that needs it. Nothing here
// includes a torch header, so nothing that links robohop loads libtorch
// until a model is used.
#include "robohop/core/error.h"
#include "robohop/core/plugin.h"
#include "robohop/models/clip_text_encoder.h"
#include "robohop/models/describers.h"
#include "robohop/models/runtime.h"
#include "robohop/models/sam_segmenter.h"
#include "robohop/models/segmenters.h"
#include "robohop/models/torch_plugin.h"

namespace robohop::models {

namespace {

constexpr const char* kPluginFile = "librobohop_torch.so";
constexpr const char* kPluginEnv = "ROBOHOP_TORCH_PLUGIN";

struct Loaded {
  const TorchPluginApi* api = nullptr;
  std::string error;
};

const Loaded& Load() {
  static const Loaded loaded = [] {
    Loaded l;
    const PluginHandle& plugin = LoadPlugin(kPluginFile, kPluginEnv);
    if (plugin.library == nullptr) {
#ifdef ROBOHOP_TORCH_PLUGIN_BUILT
      l.error = "the libtorch backend did not load: " + plugin.error;
#else
      l.error = "robohop was built without libtorch, so there is no " + std::string(kPluginFile) +
                ": install libtorch-dev (Debian) or pass -DCMAKE_PREFIX_PATH=/path/to/libtorch, and "
                "reconfigure with -DROBOHOP_WITH_TORCH=ON (or point " +
                kPluginEnv + " at a " + kPluginFile + " built with this robohop)";
#endif
      return l;
    }
    using Entry = const TorchPluginApi* (*)();
    const auto entry = reinterpret_cast<Entry>(PluginSymbol(plugin, "robohop_torch_plugin_api"));
    if (entry == nullptr) {
      l.error = plugin.path + " is not robohop's libtorch plugin (no robohop_torch_plugin_api)";
      return l;
    }
    const TorchPluginApi* api = entry();
    if (api == nullptr || api->abi != kTorchPluginAbi) {
      l.error = plugin.path + " was built for another version of robohop (ABI " +
                std::to_string(api ? api->abi : -1) + ", this robohop " + std::to_string(kTorchPluginAbi) +
                "): rebuild it";
      return l;
    }
    l.api = api;
    return l;
  }();
  return loaded;
}

const TorchPluginApi& Api(const std::string& what) {
  const Loaded& l = Load();
  Require(l.api != nullptr, what + ": " + l.error);
  return *l.api;
}

}  // namespace

bool TorchEnabled() { return Load().api != nullptr; }

bool CudaAvailable() { return TorchEnabled() && Load().api->cuda_available(); }

std::string TorchDisabledMessage() {
  const Loaded& l = Load();
  return l.api != nullptr ? std::string("the libtorch backend is available") : l.error;
}

void CheckDevice(Device device, const std::string& option) {
  Api(option + " " + fields::NameOf(device)).check_device(device, option);
}

std::unique_ptr<SamGenerator> CreateSamGenerator(const SegmenterOptions& options) {
  return Api("segmenter 'sam'").create_sam_generator(options);
}
std::unique_ptr<Segmenter> CreateSamSegmenter(const SegmenterOptions& options) {
  return Api("segmenter 'sam'").create_sam_segmenter(options);
}
std::unique_ptr<Segmenter> CreateFastSamSegmenter(const SegmenterOptions& options) {
  return Api("segmenter 'fastsam'").create_fastsam_segmenter(options);
}
std::unique_ptr<Describer> CreateDinoDescriber(const DescriberOptions& options) {
  return Api(std::string("describer '") + fields::NameOf(options.method) + "'").create_dino_describer(options);
}
std::unique_ptr<Describer> CreateClipDescriber(const DescriberOptions& options) {
  return Api("describer 'clip'").create_clip_describer(options);
}
std::unique_ptr<TextEncoder> CreateClipTextEncoder(const std::string& model_dir, Device device) {
  return Api("CLIP text encoder").create_clip_text_encoder(model_dir, device);
}

}  // namespace robohop::models
