// Segmentation behind one interface (RoboHop Sec. III-A: "we first obtain
// image segmentation from a method such as SAM"). Built in: a classical
// graph-based (Felzenszwalb) segmenter; import of precomputed COCO-RLE masks
// written by SAM's / FastSAM's automatic mask generators. The neural SAM and
// FastSAM segmenters (libtorch) implement the same interface.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/limits.h"
#include "robohop/core/types.h"

namespace robohop {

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
};

// FastSAM (YOLOv8-seg) decoding; defaults as the RoboHop authors'
// navigation code uses them.
struct FastSamOptions {
  double confidence = 0.5;  // [0, 1]
  double iou = 0.9;         // NMS IoU, (0, 1]
  int image_size = 640;     // network input (longest side, multiple of 32), [32, 4096]
  int max_detections = 300; // [1, 10000]
};

struct SegmenterOptions {
  // "felzenszwalb" (built in, classical), "coco-rle" (precomputed masks),
  // or the libtorch models "sam" and "fastsam" (robohop/models).
  std::string method = "felzenszwalb";
  // sam / fastsam: model folder (model.json + TorchScript files, written by
  // tools/export/) and the device to run it on ("cpu" or "cuda").
  std::string model_dir;
  std::string device = "cpu";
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

  // Returns false and says which field broke which rule.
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
