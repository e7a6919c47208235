#include "robohop/models/factory.h"

#include "robohop/core/error.h"
#include "robohop/models/describers.h"
#include "robohop/models/runtime.h"
#include "robohop/models/segmenters.h"

namespace robohop::models {

std::unique_ptr<Segmenter> CreateSegmenterAny(const SegmenterOptions& options) {
  RequireValid(options, "invalid segmenter options");
  if (!IsModelMethod(options.method)) return CreateSegmenter(options);
  Require(TorchEnabled(), std::string("segmenter '") + fields::NameOf(options.method) + "': " + TorchDisabledMessage());
  switch (options.method) {
    case SegmenterMethod::kSam:
      return CreateSamSegmenter(options);
    case SegmenterMethod::kFastSam:
      return CreateFastSamSegmenter(options);
    default:
      break;
  }
  throw Error(std::string("segmenter '") + fields::NameOf(options.method) + "' is no libtorch model");
}

std::unique_ptr<Describer> CreateDescriberAny(const DescriberOptions& options) {
  RequireValid(options, "invalid describer options");
  if (!IsModelMethod(options.method)) return CreateDescriber(options);
  Require(TorchEnabled(), std::string("describer '") + fields::NameOf(options.method) + "': " + TorchDisabledMessage());
  switch (options.method) {
    case DescriberMethod::kClip:
      return CreateClipDescriber(options);
    case DescriberMethod::kDinov2:
    case DescriberMethod::kDino:
      return CreateDinoDescriber(options);
    default:
      break;
  }
  throw Error(std::string("describer '") + fields::NameOf(options.method) + "' is no libtorch model");
}

}  // namespace robohop::models
