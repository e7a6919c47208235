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

#include "robohop/core/types.h"

namespace robohop {

struct SegmenterOptions {
  // "felzenszwalb" (built in, classical) or "coco-rle" (precomputed masks).
  std::string method = "felzenszwalb";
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
  virtual std::string Name() const = 0;
};

// Throws robohop::Error when options are invalid.
std::unique_ptr<Segmenter> CreateSegmenter(const SegmenterOptions& options);

// Parses one SAM-style COCO-RLE JSON file. Masks whose size differs from
// (height, width) are resized (nearest) to it. Throws robohop::Error naming
// the file on malformed JSON, a bad RLE or a foreign format.
std::vector<robohop::Segment> ReadCocoRleMasks(const std::string& json_path, int height,
                                               int width);

// Drops segments smaller than min_area_fraction of height*width.
void DropSmallSegments(std::vector<robohop::Segment>& segments, int height, int width,
                       double min_area_fraction);

}  // namespace robohop
