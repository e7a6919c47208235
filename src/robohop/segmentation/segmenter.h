// Segmentation behind one interface (RoboHop Sec. III-A: "we first obtain
// image segmentation from a method such as SAM"). Built in: a classical
// graph-based (Felzenszwalb) segmenter; import of precomputed COCO-RLE masks
// written by SAM's / FastSAM's automatic mask generators. The neural SAM and
// FastSAM segmenters (libtorch) implement the same interface.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/device.h"
#include "robohop/core/fields.h"
#include "robohop/core/limits.h"
#include "robohop/core/types.h"

namespace robohop {

// The segmenters: felzenszwalb (built in, classical), coco-rle (precomputed
// masks), the libtorch models sam and fastsam (robohop/models); and
// caller-masks, which no one chooses: a map's record of frames whose masks
// the caller gave (mapping's FrameProcessor::Complete, Python's
// MapBuilder.add_frame(masks=)), read back from maps and never run.
enum class SegmenterMethod { kFelzenszwalb, kCocoRle, kSam, kFastSam, kCallerMasks };
inline constexpr fields::EnumName<SegmenterMethod> kSegmenterMethodNames[] = {
    {SegmenterMethod::kFelzenszwalb, "felzenszwalb"},
    {SegmenterMethod::kCocoRle, "coco-rle"},
    {SegmenterMethod::kSam, "sam"},
    {SegmenterMethod::kFastSam, "fastsam"},
    {SegmenterMethod::kCallerMasks, "caller-masks", false}};
constexpr std::span<const fields::EnumName<SegmenterMethod>> EnumNames(SegmenterMethod) {
  return kSegmenterMethodNames;
}
// sam and fastsam: libtorch models with a model folder.
constexpr bool IsModelMethod(SegmenterMethod m) { return m == SegmenterMethod::kSam || m == SegmenterMethod::kFastSam; }

// SAM automatic mask generation (segment-anything's
// SamAutomaticMaskGenerator), same defaults and meaning.
struct SamOptions {
  int points_per_side = 32;             // grid of points_per_side^2 prompts, [1, 256]
  int points_per_batch = 64;            // prompts decoded together, [1, 4096]
  double pred_iou_thresh = 0.88;        // keep masks with predicted IoU >= this, [0, 1]
  double stability_score_thresh = 0.95; // [0, 1]
  double stability_score_offset = 1.0;  // logit offset of the stability score, >= 0
  double mask_threshold = 0.0;          // logit threshold of a mask
  double box_nms_thresh = 0.7;          // NMS IoU over mask boxes, (0, 1]
  int crop_n_layers = 0;                // extra crop layers, [0, 4]
  double crop_nms_thresh = 0.7;         // (0, 1]
  double crop_overlap_ratio = 512.0 / 1500.0;  // [0, 1)
  int crop_n_points_downscale_factor = 1;      // [1, 16]
  int min_mask_region_area = 0;         // remove holes/islands under this (px), >= 0

  // The fields, once (core/fields.h): names, ranges, docs; aliases are the
  // CLI's names before (--sam-points-per-side).
  template <class V>
  void Describe(V& v) {
    using fields::AtLeast, fields::In, fields::OpenClosed;
    v(points_per_side, {.name = "points_per_side", .range = In(1, 256), .unit = "points",
                        .doc = "SAM: prompt grid of points_per_side^2 points", .alias = "sam_points_per_side"});
    v(points_per_batch, {.name = "points_per_batch", .range = In(1, 4096), .unit = "prompts",
                         .doc = "SAM: prompts decoded together", .alias = "sam_points_per_batch"});
    v(pred_iou_thresh, {.name = "pred_iou_thresh", .range = In(0, 1),
                        .doc = "SAM: keep masks with predicted IoU >= this", .alias = "sam_pred_iou_thresh"});
    v(stability_score_thresh, {.name = "stability_score_thresh", .range = In(0, 1),
                               .doc = "SAM: keep masks with stability score >= this",
                               .alias = "sam_stability_thresh"});
    v(stability_score_offset, {.name = "stability_score_offset", .range = AtLeast(0), .unit = "logit",
                               .doc = "SAM: logit offset of the stability score"});
    v(mask_threshold, {.name = "mask_threshold", .unit = "logit", .doc = "SAM: logit threshold of a mask"});
    v(box_nms_thresh, {.name = "box_nms_thresh", .range = OpenClosed(0, 1), .unit = "IoU",
                       .doc = "SAM: NMS IoU over mask boxes", .alias = "sam_box_nms"});
    v(crop_n_layers, {.name = "crop_n_layers", .range = In(0, 4), .unit = "layers",
                      .doc = "SAM: extra crop layers", .alias = "sam_crop_layers"});
    v(crop_nms_thresh, {.name = "crop_nms_thresh", .range = OpenClosed(0, 1), .unit = "IoU",
                        .doc = "SAM: NMS IoU between crops"});
    v(crop_overlap_ratio, {.name = "crop_overlap_ratio", .range = {.lo = 0, .hi = 1, .hi_open = true},
                           .unit = "fraction", .doc = "SAM: overlap of neighbouring crops"});
    v(crop_n_points_downscale_factor, {.name = "crop_n_points_downscale_factor", .range = In(1, 16),
                                       .doc = "SAM: points per side shrink by this factor per crop layer"});
    v(min_mask_region_area, {.name = "min_mask_region_area", .range = AtLeast(0), .unit = "px",
                             .doc = "SAM: remove mask holes/islands under this area (0 = off)",
                             .alias = "sam_min_region_area"});
  }
};

// FastSAM (YOLOv8-seg) decoding; defaults as the RoboHop authors'
// navigation code uses them.
struct FastSamOptions {
  double confidence = 0.5;  // [0, 1]
  double iou = 0.9;         // NMS IoU, (0, 1]
  int image_size = 640;     // network input (longest side, multiple of 32), [32, 4096]
  int max_detections = 300; // [1, 10000]

  // The fields, once (core/fields.h). image_size must also be a multiple of
  // 32 (SegmenterOptions::IsValid).
  template <class V>
  void Describe(V& v) {
    using fields::In, fields::OpenClosed;
    v(confidence, {.name = "confidence", .range = In(0, 1), .doc = "FastSAM: confidence threshold",
                   .alias = "fastsam_conf"});
    v(iou, {.name = "iou", .range = OpenClosed(0, 1), .unit = "IoU", .doc = "FastSAM: NMS IoU threshold",
            .alias = "fastsam_iou"});
    v(image_size, {.name = "image_size", .range = In(32, 4096), .unit = "px",
                   .doc = "FastSAM: network input, longest side (a multiple of 32)", .alias = "fastsam_imgsz"});
    v(max_detections, {.name = "max_detections", .range = In(1, 10000), .unit = "detections",
                       .doc = "FastSAM: most detections kept"});
  }
};

struct SegmenterOptions {
  SegmenterMethod method = SegmenterMethod::kFelzenszwalb;
  // sam / fastsam: model folder (model.json + TorchScript files, written by
  // tools/export/) and the device to run it on.
  std::string model_dir;
  Device device = Device::kCpu;
  SamOptions sam;
  FastSamOptions fastsam;
  // Segments smaller than this fraction of the image area are dropped
  // (the paper drops segments under 0.2%). Range [0, 1).
  double min_area_fraction = 0.002;
  // Felzenszwalb: scale parameter k (larger = bigger regions), > 0.
  double felzenszwalb_k = 300.0;
  // Felzenszwalb: Gaussian pre-smoothing sigma in pixels, >= 0.
  double felzenszwalb_sigma = 0.8;
  // Felzenszwalb: minimum component size in pixels before merging, >= 1.
  int felzenszwalb_min_size = 50;
  // Felzenszwalb: components whose interior (pixels with all 4 neighbours
  // inside) is under this fraction of their area are slivers (the 1-2 px
  // rings left along sharp edges) and are merged into the adjacent region of
  // closest colour. [0, 1]; 0 = off.
  double felzenszwalb_sliver_fraction = 0.2;
  // coco-rle: folder holding one `<image stem>.json` per image, each a JSON
  // array of SAM records {"segmentation": {"size": [h, w], "counts": str|[int]},
  // "predicted_iou", "stability_score", ...} (SAM output_mode="coco_rle").
  std::string masks_dir;

  // The fields, once (core/fields.h); aliases are the names the CLI and
  // Python knew them by before ("segmenter", "min_area", "masks"). `device`
  // has none: the front ends' --device / device= sets the segmenter's, the
  // describer's and CLIP's at once.
  template <class V>
  void Describe(V& v) {
    using fields::Above, fields::AtLeast, fields::In;
    v(method, {.name = "method", .doc = "segmenter: felzenszwalb (built in), coco-rle (precomputed masks), "
                                        "or the libtorch models sam, fastsam",
               .alias = "segmenter"});
    v(model_dir, {.name = "model_dir", .doc = "sam/fastsam: model folder (model.json + TorchScript, tools/export/)",
                  .alias = "segmenter_model"});
    v(device, {.name = "device", .doc = "sam/fastsam: the device the model runs on"});
    v.Group("sam", sam);
    v.Group("fastsam", fastsam);
    v(min_area_fraction, {.name = "min_area_fraction", .range = {.lo = 0, .hi = 1, .hi_open = true},
                          .unit = "of the image area", .doc = "segments under this fraction of the image are dropped",
                          .alias = "min_area"});
    v(felzenszwalb_k, {.name = "felzenszwalb_k", .range = Above(0),
                       .doc = "Felzenszwalb: scale parameter k (larger = bigger regions)", .alias = "felzenszwalb_k"});
    v(felzenszwalb_sigma, {.name = "felzenszwalb_sigma", .range = AtLeast(0), .unit = "px",
                           .doc = "Felzenszwalb: Gaussian pre-smoothing sigma", .alias = "felzenszwalb_sigma"});
    v(felzenszwalb_min_size, {.name = "felzenszwalb_min_size", .range = AtLeast(1), .unit = "px",
                              .doc = "Felzenszwalb: minimum component size before merging",
                              .alias = "felzenszwalb_min_size"});
    v(felzenszwalb_sliver_fraction, {.name = "felzenszwalb_sliver_fraction", .range = In(0, 1),
                                     .unit = "of the area",
                                     .doc = "Felzenszwalb: components with less interior than this are merged "
                                            "(0 = off)"});
    v(masks_dir, {.name = "masks_dir", .doc = "coco-rle: folder of <image stem>.json SAM mask files",
                  .alias = "masks"});
  }
  // The declared ranges and choices (Describe), then: sam/fastsam need
  // model_dir, coco-rle masks_dir, fastsam.image_size a multiple of 32.
  // Returns false and says which field (its name in Describe, e.g.
  // "sam.points_per_side") broke which rule.
  bool IsValid(std::string* error) const;
};

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  // Segments a BGR 8-bit image. `image_path` identifies the image (importers
  // use its stem to find precomputed masks). Masks are at the image's size;
  // segments under min_area_fraction are already dropped. Throws
  // robohop::Error on bad input (naming the file).
  virtual std::vector<robohop::Segment> Segment(const cv::Mat& image_bgr,
                                                const std::string& image_path) = 0;
  // The same, given also the frame as it came (`source_bgr`, as in
  // Describer::DescribeFrame; empty: none): SAM and FastSAM resize
  // `source_bgr` straight to their input size and return masks at
  // `image_bgr`'s size. The others segment `image_bgr` (the default).
  virtual std::vector<robohop::Segment> SegmentFrame(const cv::Mat& image_bgr, const cv::Mat& source_bgr,
                                                     const std::string& image_path) {
    (void)source_bgr;
    return Segment(image_bgr, image_path);
  }
  virtual std::string Name() const = 0;
};

// Throws robohop::Error when options are invalid.
std::unique_ptr<Segmenter> CreateSegmenter(const SegmenterOptions& options);

// Parses one SAM-style COCO-RLE JSON file. Masks whose size differs from
// (height, width) are resized (nearest) to it; their aspect ratio must be the
// image's (within a pixel of rounding). Throws robohop::Error naming the file
// on malformed JSON, a bad RLE, a foreign format, another aspect ratio, or a
// file or mask beyond `limits` (max_json_bytes, max_mask_side,
// max_mask_pixels), all checked before the mask is decoded.
std::vector<robohop::Segment> ReadCocoRleMasks(const std::string& json_path, int height,
                                               int width, const InputLimits& limits = {});

// Drops segments smaller than min_area_fraction of height*width.
void DropSmallSegments(std::vector<robohop::Segment>& segments, int height, int width,
                       double min_area_fraction);

}  // namespace robohop
