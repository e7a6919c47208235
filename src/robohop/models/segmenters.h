// Neural segmenters (libtorch) behind robohop::Segmenter:
//  - "sam": SAM automatic mask generation (points grid, batched prompt
//    decoding, multimask outputs, predicted-IoU and stability filters, box
//    NMS, optional crop layers, small-region removal), SAM's defaults;
//  - "fastsam": YOLOv8-seg decoding (confidence, NMS, prototype masks
//    cropped to boxes and upsampled).
// Both read a model folder (model_folder.h). In a build without libtorch
// they throw robohop::Error with TorchDisabledMessage().
#pragma once

#include <memory>

#include "robohop/segmentation/segmenter.h"

namespace robohop::models {

std::unique_ptr<Segmenter> CreateSamSegmenter(const SegmenterOptions& options);
std::unique_ptr<Segmenter> CreateFastSamSegmenter(const SegmenterOptions& options);

}  // namespace robohop::models
