// Describers and the CLIP text encoder in a build without libtorch.
#include "robohop/core/error.h"
#include "robohop/models/clip_text_encoder.h"
#include "robohop/models/describers.h"
#include "robohop/models/runtime.h"

namespace robohop::models {

std::unique_ptr<Describer> CreateDinoDescriber(const DescriberOptions& options) {
  throw Error("describer '" + options.method + "': " + TorchDisabledMessage());
}
std::unique_ptr<Describer> CreateClipDescriber(const DescriberOptions& options) {
  throw Error("describer 'clip': " + TorchDisabledMessage());
}
std::unique_ptr<TextEncoder> CreateClipTextEncoder(const std::string&, const std::string&) {
  throw Error("CLIP text encoder: " + TorchDisabledMessage());
}

}  // namespace robohop::models
