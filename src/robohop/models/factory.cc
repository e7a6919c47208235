#include "robohop/models/factory.h"

#include "robohop/core/error.h"
#include "robohop/models/describers.h"
#include "robohop/models/runtime.h"
#include "robohop/models/segmenters.h"

namespace robohop::models {

bool IsModelMethod(const std::string& m) {
  return m == "sam" || m == "fastsam" || m == "dinov2" || m == "dino" || m == "clip";
}

std::unique_ptr<Segmenter> CreateSegmenterAny(const SegmenterOptions& options) {
  RequireValid(options, "invalid segmenter options");
  if (!IsModelMethod(options.method)) return CreateSegmenter(options);
  Require(TorchEnabled(), "segmenter '" + options.method + "': " + TorchDisabledMessage());
  if (options.method == "sam") return CreateSamSegmenter(options);
  Require(options.method == "fastsam", "unknown segmenter '" + options.method + "'");
  return CreateFastSamSegmenter(options);
}

std::unique_ptr<Describer> CreateDescriberAny(const DescriberOptions& options) {
  RequireValid(options, "invalid describer options");
  if (!IsModelMethod(options.method)) return CreateDescriber(options);
  Require(TorchEnabled(), "describer '" + options.method + "': " + TorchDisabledMessage());
  if (options.method == "clip") return CreateClipDescriber(options);
  Require(options.method == "dinov2" || options.method == "dino",
          "unknown describer '" + options.method + "'");
  return CreateDinoDescriber(options);
}

}  // namespace robohop::models
