// FastSAM (YOLOv8-seg) decoding, torch-free on float buffers, with
// ultralytics' semantics:
//  - LetterBox(new_shape=(S, S), auto=False, center=True, colour 114):
//    r = min(S/h, S/w), resize to round(w*r) x round(h*r) (bilinear), pad
//    (dw/2 -0.1 / +0.1 rounding) to S x S;
//  - non_max_suppression(preds, conf, iou, nc=1, max_det): preds is
//    [4 + nc + 32, N] (cx, cy, w, h, class scores, mask coefficients); keep
//    max class score > conf, boxes xywh -> xyxy, top max_nms=30000 by score,
//    class-offset NMS (torchvision nms, IoU > iou suppressed), max_det;
//  - process_mask(protos, coeffs, boxes, (S, S), upsample=True):
//    sigmoid(coeffs @ protos), crop_mask to the box scaled to the proto
//    grid, bilinear upsample to S x S, > 0.5;
//  - undo the letterbox: take the unpadded area, resize (bilinear) to the
//    image size, > 0.5 (as ultralytics scale_image on the mask).
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/types.h"
#include "robohop/segmentation/segmenter.h"

namespace robohop::models::fastsam {

struct Letterbox {
  int size = 0;              // S
  int new_w = 0, new_h = 0;  // resized image inside the square
  int left = 0, top = 0;     // padding before
  double gain = 1.0;         // r
};
Letterbox ComputeLetterbox(int image_h, int image_w, int size);
// BGR image -> S x S BGR letterboxed image.
cv::Mat ApplyLetterbox(const cv::Mat& bgr, const Letterbox& lb);

struct Detection {
  std::array<float, 4> box{};  // xyxy, letterboxed input frame
  float score = 0;
  int cls = 0;
  std::vector<float> coeffs;   // nm mask coefficients
};

// preds: channels x n row-major ([4 + nc + nm, N] of one image).
std::vector<Detection> DecodePredictions(const float* preds, int channels, int n,
                                         int num_classes, double confidence, double iou,
                                         int max_det);

// Binary mask (CV_8U 0/1) S x S of one detection; protos nm x mh x mw.
cv::Mat ProcessMask(const float* protos, int nm, int mh, int mw, const Detection& det,
                    int input_h, int input_w);
// Letterboxed mask -> image-size mask (CV_8U 0/1).
cv::Mat UndoLetterbox(const cv::Mat& mask, const Letterbox& lb, int image_h, int image_w);

// Everything after the network: detections -> robohop segments (image
// frame; predicted_iou = detection confidence), in detection order.
std::vector<Segment> DecodeSegments(const float* preds, int channels, int n, const float* protos,
                                    int nm, int mh, int mw, const Letterbox& lb, int image_h,
                                    int image_w, const FastSamOptions& options);

// Throws robohop::Error naming the segmenter.fastsam field.
void CheckFastSamOptions(const FastSamOptions& options);

}  // namespace robohop::models::fastsam
