// SAM automatic mask generation after the networks, torch-free: what
// SamAutomaticMaskGenerator does with the prompt decoder's outputs.
//
//   plans = PlanCrops(h, w, options)           // crop boxes + points per crop
//   for each plan: encode the crop (1024 longest side), then for each batch
//     of plan.points: decode -> acc.AddBatch(low-res logits, iou, points)
//     candidates += acc.Finish()               // NMS inside the crop
//   records = MergeCrops(candidates, ...)      // crop NMS, small regions
//
// Per mask, as SAM: predicted IoU > pred_iou_thresh; logits upsampled
// (256 -> 1024 bilinear, crop to the resized input, -> crop size bilinear);
// stability score (>= stability_score_thresh) on the upsampled logits;
// mask = logits > mask_threshold; box; boxes near a crop edge (not the
// image edge) dropped; NMS box_nms_thresh inside a crop by predicted IoU;
// across crops NMS crop_nms_thresh preferring smaller crops; then
// optional remove_small_regions + NMS max(box, crop) preferring unchanged.
// The upsampling is computed only where a value can exceed
// mask_threshold - offset (sam_resize.h), which is exact.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "robohop/core/types.h"
#include "robohop/models/sam_amg.h"
#include "robohop/models/sam_resize.h"
#include "robohop/segmentation/segmenter.h"

namespace robohop::models::sam {

// One output mask with SamAutomaticMaskGenerator's fields.
struct SamMaskRecord {
  RleMask segmentation;             // image size, COCO RLE
  std::int64_t area = 0;
  std::array<int, 4> bbox{};        // XYWH from the inclusive-max box (SAM)
  float predicted_iou = 0;
  Point2 point_coords;              // prompt point, image frame
  float stability_score = 0;
  std::array<int, 4> crop_box{};    // XYWH
};

struct CropPlan {
  BoxXyxy crop_box;           // image frame
  int layer = 0;
  std::vector<Point2> points; // crop frame (grid * crop size)
  std::array<int, 2> resized{0, 0};  // (h, w) after ResizeLongestSide
};

// Throws robohop::Error (naming the SamOptions field) on invalid options.
void CheckSamOptions(const SamOptions& options);
std::vector<CropPlan> PlanCrops(int image_h, int image_w, const SamOptions& options,
                                int encoder_size = 1024);

// A kept mask before the final merge, image frame (stored as RLE, as SAM
// does after each batch, so that a crop's candidates stay small).
struct MaskCandidate {
  RleMask rle;           // image size
  std::int64_t area = 0;
  BoxXyxy box;           // inclusive max, image frame
  float predicted_iou = 0, stability_score = 0;
  Point2 point;          // image frame
  BoxXyxy crop_box;
};

class CropAccumulator {
 public:
  CropAccumulator(const SamOptions& options, const CropPlan& plan, int image_h, int image_w,
                  int low_res = 256, int encoder_size = 1024);
  // logits: batch x masks x low_res x low_res floats, iou: batch x masks;
  // points: the batch's prompts (crop frame).
  void AddBatch(const float* logits, const float* iou, int batch, int masks_per_point,
                const Point2* points);
  // NMS inside the crop; moves the survivors out (image frame).
  std::vector<MaskCandidate> Finish();
  int decoded() const { return decoded_; }

 private:
  SamOptions options_;
  CropPlan plan_;
  int image_h_, image_w_, low_res_;
  std::vector<LinearTaps> ty_, tx_;
  std::vector<float> scratch_;
  std::vector<MaskCandidate> kept_;
  int decoded_ = 0;
};

std::vector<SamMaskRecord> MergeCrops(std::vector<MaskCandidate> candidates, int n_crops,
                                      const SamOptions& options, int image_h, int image_w);

// robohop segments (MakeSegment) carrying predicted_iou / stability_score.
std::vector<Segment> RecordsToSegments(const std::vector<SamMaskRecord>& records);
// SAM's output_mode="coco_rle" list; ReadCocoRleMasks reads it back.
nlohmann::json RecordsToJson(const std::vector<SamMaskRecord>& records);
void WriteRecordsJson(const std::vector<SamMaskRecord>& records, const std::string& path);

}  // namespace robohop::models::sam
