#include "robohop/segmentation/segmenter.h"

#include <cmath>

#include "robohop/core/error.h"
#include "robohop/segmentation/segmenters_internal.h"

namespace robohop {
namespace {
constexpr const char* kValidMethods = "\"felzenszwalb\", \"coco-rle\", \"sam\", \"fastsam\"";
}  // namespace

bool SegmenterOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (method != "felzenszwalb" && method != "coco-rle" && method != "sam" && method != "fastsam")
    return fail("SegmenterOptions.method: unknown method \"" + method + "\"; valid: " +
                kValidMethods);
  const bool model = method == "sam" || method == "fastsam";
  if (model && model_dir.empty())
    return fail("SegmenterOptions.model_dir must be set for method \"" + method +
                "\" (a model folder written by tools/export/)");
  if (model && device != "cpu" && device != "cuda")
    return fail("SegmenterOptions.device must be \"cpu\" or \"cuda\", got \"" + device + "\"");
  // The SAM and FastSAM options are checked whatever the method, so a bad
  // value given for the other method is not silently ignored.
  {
    const SamOptions& o = sam;
    auto in01 = [](double v) { return v >= 0.0 && v <= 1.0; };
    if (o.points_per_side < 1 || o.points_per_side > 256)
      return fail("SamOptions.points_per_side must be in [1, 256], got " + std::to_string(o.points_per_side));
    if (o.points_per_batch < 1 || o.points_per_batch > 4096)
      return fail("SamOptions.points_per_batch must be in [1, 4096], got " + std::to_string(o.points_per_batch));
    if (!in01(o.pred_iou_thresh))
      return fail("SamOptions.pred_iou_thresh must be in [0, 1], got " + std::to_string(o.pred_iou_thresh));
    if (!in01(o.stability_score_thresh))
      return fail("SamOptions.stability_score_thresh must be in [0, 1], got " +
                  std::to_string(o.stability_score_thresh));
    if (!(o.stability_score_offset >= 0.0) || !std::isfinite(o.stability_score_offset))
      return fail("SamOptions.stability_score_offset must be >= 0, got " +
                  std::to_string(o.stability_score_offset));
    if (!std::isfinite(o.mask_threshold))
      return fail("SamOptions.mask_threshold must be finite");
    if (!(o.box_nms_thresh > 0.0 && o.box_nms_thresh <= 1.0))
      return fail("SamOptions.box_nms_thresh must be in (0, 1], got " + std::to_string(o.box_nms_thresh));
    if (o.crop_n_layers < 0 || o.crop_n_layers > 4)
      return fail("SamOptions.crop_n_layers must be in [0, 4], got " + std::to_string(o.crop_n_layers));
    if (!(o.crop_nms_thresh > 0.0 && o.crop_nms_thresh <= 1.0))
      return fail("SamOptions.crop_nms_thresh must be in (0, 1], got " + std::to_string(o.crop_nms_thresh));
    if (!(o.crop_overlap_ratio >= 0.0 && o.crop_overlap_ratio < 1.0))
      return fail("SamOptions.crop_overlap_ratio must be in [0, 1), got " +
                  std::to_string(o.crop_overlap_ratio));
    if (o.crop_n_points_downscale_factor < 1 || o.crop_n_points_downscale_factor > 16)
      return fail("SamOptions.crop_n_points_downscale_factor must be in [1, 16], got " +
                  std::to_string(o.crop_n_points_downscale_factor));
    if (o.min_mask_region_area < 0)
      return fail("SamOptions.min_mask_region_area must be >= 0, got " +
                  std::to_string(o.min_mask_region_area));
  }
  {
    const FastSamOptions& o = fastsam;
    if (!(o.confidence >= 0.0 && o.confidence <= 1.0))
      return fail("FastSamOptions.confidence must be in [0, 1], got " + std::to_string(o.confidence));
    if (!(o.iou > 0.0 && o.iou <= 1.0))
      return fail("FastSamOptions.iou must be in (0, 1], got " + std::to_string(o.iou));
    if (o.image_size < 32 || o.image_size > 4096 || o.image_size % 32 != 0)
      return fail("FastSamOptions.image_size must be a multiple of 32 in [32, 4096], got " +
                  std::to_string(o.image_size));
    if (o.max_detections < 1 || o.max_detections > 10000)
      return fail("FastSamOptions.max_detections must be in [1, 10000], got " +
                  std::to_string(o.max_detections));
  }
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
  Require(options.method != "sam" && options.method != "fastsam",
          "segmenter \"" + options.method +
              "\" is a libtorch model: create it with robohop::models::CreateSegmenterAny");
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
