#include "robohop/segmentation/segmenter.h"

#include <cmath>

#include "robohop/core/error.h"
#include "robohop/segmentation/segmenters_internal.h"

namespace robohop {

bool SegmenterOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  // The declared ranges and choices (Describe). The SAM and FastSAM options
  // are checked whatever the method, so a bad value given for the other
  // method is not silently ignored.
  if (!fields::CheckRanges(*this, error)) return false;
  if (IsModelMethod(method) && model_dir.empty())
    return fail(std::string("model_dir must be set for method \"") + fields::NameOf(method) +
                "\" (a model folder written by tools/export/)");
  if (fastsam.image_size % 32 != 0)
    return fail("fastsam.image_size must be a multiple of 32, got " + std::to_string(fastsam.image_size));
  if (method == SegmenterMethod::kCocoRle && masks_dir.empty())
    return fail("masks_dir must be set for method \"coco-rle\"");
  return true;
}

std::unique_ptr<Segmenter> CreateSegmenter(const SegmenterOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  switch (options.method) {
    case SegmenterMethod::kFelzenszwalb:
      return internal::MakeFelzenszwalbSegmenter(options);
    case SegmenterMethod::kCocoRle:
      return internal::MakeCocoRleSegmenter(options);
    case SegmenterMethod::kSam:
    case SegmenterMethod::kFastSam:
      throw Error(std::string("segmenter \"") + fields::NameOf(options.method) +
                  "\" is a libtorch model: create it with robohop::models::CreateSegmenterAny");
    case SegmenterMethod::kCallerMasks:
      break;  // refused by IsValid (no one chooses it)
  }
  throw Error("segmenter \"caller-masks\" runs no segmenter: give the frame's masks");
}

// Empty segments (area 0, e.g. a tiny mask lost when resizing) are always
// dropped: they have no centroid.
void DropSmallSegments(std::vector<Segment>& segments, int height, int width,
                       double min_area_fraction) {
  const double min_area = min_area_fraction * static_cast<double>(height) * width;
  std::erase_if(segments, [&](const Segment& s) {
    return s.area <= 0 || static_cast<double>(s.area) < min_area;
  });
}

}  // namespace robohop
