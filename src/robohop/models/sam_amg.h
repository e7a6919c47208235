// Building blocks of SAM's automatic mask generator (segment_anything/
// utils/amg.py and automatic_mask_generator.py), torch-free, with the same
// formulas and conventions:
//  - point grids in [0, 1] (build_point_grid / build_all_layer_point_grids),
//  - crop boxes XYXY (generate_crop_boxes),
//  - ResizeLongestSide(1024) shapes and point coordinates,
//  - stability score, mask -> box (inclusive max corner, [0,0,0,0] when
//    empty), greedy NMS (torchvision nms: stable descending sort, suppress
//    IoU > threshold, box area (x1-x0)*(y1-y0)), is_box_near_crop_edge,
//  - remove_small_regions (holes / islands, 8-connectivity).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/rle.h"

namespace robohop::models::sam {

struct Point2 {
  double x = 0, y = 0;
};
// Integer box, XYXY. Mask boxes (MaskBox) have an inclusive max corner as in
// SAM's batched_mask_to_box; crop boxes an exclusive one.
struct BoxXyxy {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool operator==(const BoxXyxy&) const = default;
};

// build_point_grid: n x n points in [0,1]^2, offset 1/(2n), row-major (y
// outer, x inner).
std::vector<Point2> BuildPointGrid(int n_per_side);
// One grid per layer 0..n_layers: int(n_per_side / scale_per_layer^i) per side.
std::vector<std::vector<Point2>> BuildAllLayerPointGrids(int n_per_side, int n_layers,
                                                         int scale_per_layer);

struct CropBoxes {
  std::vector<BoxXyxy> boxes;  // first = whole image
  std::vector<int> layers;     // layer index of each box
};
// generate_crop_boxes((im_h, im_w), n_layers, overlap_ratio).
CropBoxes GenerateCropBoxes(int im_h, int im_w, int n_layers, double overlap_ratio);

// ResizeLongestSide.get_preprocess_shape: (new_h, new_w).
std::array<int, 2> PreprocessShape(int h, int w, int long_side);
// ResizeLongestSide.apply_coords: point in an (h, w) image -> resized frame.
Point2 ApplyCoords(Point2 p, int h, int w, int long_side);

// calculate_stability_score on one logit map of n values.
float StabilityScore(const float* logits, std::size_t n, float mask_threshold, float offset);

// batched_mask_to_box for one CV_8U mask (non-zero = inside).
BoxXyxy MaskBox(const cv::Mat& mask);

// Greedy NMS; returns kept indices in descending score order.
std::vector<int> Nms(const std::vector<std::array<float, 4>>& boxes,
                     const std::vector<float>& scores, double iou_threshold);
std::vector<int> Nms(const std::vector<BoxXyxy>& boxes, const std::vector<float>& scores,
                     double iou_threshold);

// is_box_near_crop_edge: `box` in crop coordinates, crop and image boxes in
// image coordinates, atol 20 px.
bool IsBoxNearCropEdge(const BoxXyxy& box, const BoxXyxy& crop_box, const BoxXyxy& image_box,
                       double atol = 20.0);

enum class RegionMode { kHoles, kIslands };
// remove_small_regions in place on a CV_8U 0/1 (or 0/255) mask; returns
// whether anything changed. The result is 0/1.
bool RemoveSmallRegions(cv::Mat& mask, int area_threshold, RegionMode mode);

// COCO RLE (column-major) of an image_h x image_w mask that is zero
// outside `region` (CV_8U, non-zero = inside) placed at (x0, y0).
RleMask EncodeRegion(const cv::Mat& region, int x0, int y0, int image_h, int image_w);

}  // namespace robohop::models::sam
