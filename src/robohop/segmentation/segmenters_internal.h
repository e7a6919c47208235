// Constructors of the built-in segmenters, used by CreateSegmenter.
// Options are already validated.
#pragma once

#include <memory>

#include "robohop/segmentation/segmenter.h"

namespace robohop::internal {

std::unique_ptr<Segmenter> MakeFelzenszwalbSegmenter(const SegmenterOptions& options);
std::unique_ptr<Segmenter> MakeCocoRleSegmenter(const SegmenterOptions& options);

}  // namespace robohop::internal
