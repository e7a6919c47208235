// SAM automatic mask generation as a robohop Segmenter, with access to SAM's
// own per-mask records (sam_amg_pipeline.h: segmentation RLE, area, bbox,
// predicted_iou, point_coords, stability_score, crop_box) and per-stage
// timings. Torch-free header; CreateSamGenerator throws robohop::Error with
// TorchDisabledMessage() in a build without libtorch.
//
// Per frame: for each crop box (the image, plus crop layers): resize the
// longest side to the encoder size (1024), normalize with the folder's
// pixel_mean/std, pad bottom-right, run image_encoder once; decode the
// crop's points in batches of points_per_batch through prompt_decoder;
// then the AMG core (sam_amg_pipeline.h) on the low-res logits.
// Load-time checks: kind "sam", both role files, and the decoder's output
// layout on a probe ([B,3,L,L] masks, [B,3] IoU); the encoder's output
// ([1, feature_dim, S/16, S/16]) is checked on each frame (a probe would
// cost a full encoder pass at load).
#pragma once

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/models/sam_amg_pipeline.h"
#include "robohop/segmentation/segmenter.h"

namespace robohop::models {

struct SamTiming {
  double preprocess_ms = 0;   // crop, resize, normalize, pad, upload
  double encoder_ms = 0;      // image_encoder forward calls
  double decoder_ms = 0;      // prompt_decoder forward calls (+ point tensors, download)
  double postprocess_ms = 0;  // AMG core: upsampling, filters, NMS, RLE, records
  int crops = 0;
  int decoder_calls = 0;
  int masks_decoded = 0;      // points x 3
};

class SamGenerator : public Segmenter {
 public:
  // SAM's records for the image (BGR 8-bit), in SAM's output order.
  virtual std::vector<sam::SamMaskRecord> Generate(const cv::Mat& image_bgr) = 0;
  // Timings of the last Generate / Segment call.
  virtual const SamTiming& last_timing() const = 0;
};

// options.model_dir (kind "sam"), options.device, options.sam.
std::unique_ptr<SamGenerator> CreateSamGenerator(const SegmenterOptions& options);

}  // namespace robohop::models
