// Torch-free pre/post-processing of the neural describers:
//  - PatchWeights: each mask's area-weighted coverage of a ViT patch grid
//    (the mask resized to the grid by pixel-area averaging), so that mask
//    pooling of dense patch features is one matrix product (DINO/DINOv2);
//  - PoolPatchFeatures: weights x features, divided by the mask's weight,
//    rows l2-normalized;
//  - SegmentCrop: a segment's padded, square bbox crop with everything
//    outside the mask (and outside the image) set to a fill colour, resized
//    to the network input (CLIP per-segment embeddings).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/matrix.h"
#include "robohop/core/types.h"

namespace robohop::models {

// Row s = segment s; column gy * grid_w + gx = patch (gy, gx) of a grid laid
// over the whole image (row-major, as ViT patch tokens). Entry = fraction of
// that patch cell covered by the mask. A mask too small to register (all
// zeros) gets weight 1 at the patch holding its centroid. Masks must be at
// `image_size`. Throws robohop::Error on a mask of another size.
Matrix PatchWeights(const std::vector<Segment>& segments, cv::Size image_size, int grid_h,
                    int grid_w);

// (weights * features) with each row divided by its weight sum, then
// l2-normalized. features: grid cells x D.
Matrix PoolPatchFeatures(const Matrix& weights, const Matrix& features);

struct CropOptions {
  double padding = 0.1;     // each side grows by this fraction of the bbox's longer side, [0, 2]
  cv::Scalar fill{0, 0, 0}; // BGR colour outside the mask (the model's pixel mean)
  cv::Size size{224, 224};  // output size
};

// The crop of `segment` from `image_bgr` (8UC3): the bbox padded and
// squared around its centre, background = fill. The mask may be at another
// size than the image (masks at the processing size, the image as it came:
// issue 31): its box and mask are then scaled to the image (per axis; the
// mask by nearest neighbour), so the crop keeps the image's own detail.
cv::Mat SegmentCrop(const cv::Mat& image_bgr, const Segment& segment, const CropOptions& options);

// What a neural model resizes to its input: `source` (the frame as it came,
// Describer::DescribeFrame), or `image` when `source` is empty. Throws
// robohop::Error naming `what` when `source` is not an 8-bit BGR image.
const cv::Mat& ModelSource(const cv::Mat& image, const cv::Mat& source, const std::string& what);

}  // namespace robohop::models
