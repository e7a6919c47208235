// One entry point for every segmenter and describer robohop has: the built-in
// ones (robohop::CreateSegmenter / CreateDescriber: felzenszwalb, coco-rle,
// classical, npy) and the libtorch models of this module (sam, fastsam;
// dinov2, dino, clip). Throws robohop::Error on invalid options or, for a
// model method in a build without libtorch, with TorchDisabledMessage().
#pragma once

#include <memory>
#include <string>

#include "robohop/description/describer.h"
#include "robohop/segmentation/segmenter.h"

namespace robohop::models {

std::unique_ptr<Segmenter> CreateSegmenterAny(const SegmenterOptions& options);
std::unique_ptr<Describer> CreateDescriberAny(const DescriberOptions& options);

}  // namespace robohop::models
