// SAM / FastSAM in a build without libtorch: creating them says how to
// enable the backend.
#include "robohop/core/error.h"
#include "robohop/models/runtime.h"
#include "robohop/models/sam_segmenter.h"
#include "robohop/models/segmenters.h"

namespace robohop::models {

std::unique_ptr<SamGenerator> CreateSamGenerator(const SegmenterOptions&) {
  throw Error(TorchDisabledMessage());
}
std::unique_ptr<Segmenter> CreateSamSegmenter(const SegmenterOptions&) {
  throw Error(TorchDisabledMessage());
}
std::unique_ptr<Segmenter> CreateFastSamSegmenter(const SegmenterOptions&) {
  throw Error(TorchDisabledMessage());
}

}  // namespace robohop::models
