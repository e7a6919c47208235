#include "robohop/segmentation/segmenter.h"

#include <cmath>

#include "robohop/core/error.h"
#include "robohop/segmentation/segmenters_internal.h"

namespace robohop {
namespace {
constexpr const char* kValidMethods = "\"felzenszwalb\", \"coco-rle\"";
}  // namespace

bool SegmenterOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (method != "felzenszwalb" && method != "coco-rle")
    return fail("SegmenterOptions.method: unknown method \"" + method + "\"; valid: " +
                kValidMethods);
  if (!(min_area_fraction >= 0.0 && min_area_fraction < 1.0))
    return fail("SegmenterOptions.min_area_fraction must be in [0, 1), got " +
                std::to_string(min_area_fraction));
  if (!(felzenszwalb_k > 0.0) || !std::isfinite(felzenszwalb_k))
    return fail("SegmenterOptions.felzenszwalb_k must be > 0, got " +
                std::to_string(felzenszwalb_k));
  if (!(felzenszwalb_sigma >= 0.0) || !std::isfinite(felzenszwalb_sigma))
    return fail("SegmenterOptions.felzenszwalb_sigma must be >= 0, got " +
                std::to_string(felzenszwalb_sigma));
  if (felzenszwalb_min_size < 1)
    return fail("SegmenterOptions.felzenszwalb_min_size must be >= 1, got " +
                std::to_string(felzenszwalb_min_size));
  if (!(felzenszwalb_sliver_fraction >= 0.0 && felzenszwalb_sliver_fraction <= 1.0))
    return fail("SegmenterOptions.felzenszwalb_sliver_fraction must be in [0, 1], got " +
                std::to_string(felzenszwalb_sliver_fraction));
  if (method == "coco-rle" && masks_dir.empty())
    return fail("SegmenterOptions.masks_dir must be set for method \"coco-rle\"");
  return true;
}

std::unique_ptr<Segmenter> CreateSegmenter(const SegmenterOptions& options) {
  std::string error;
  Require(options.IsValid(&error), error);
  if (options.method == "felzenszwalb") return internal::MakeFelzenszwalbSegmenter(options);
  return internal::MakeCocoRleSegmenter(options);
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
