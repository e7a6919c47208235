// Binary masks as COCO-style run-length encodings (column-major runs that
// start with a run of zeros), the format pycocotools and SAM's automatic mask
// generator write ("coco_rle" output mode).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "robohop/core/limits.h"

namespace robohop {

struct RleMask {
  int height = 0;
  int width = 0;
  // Alternating run lengths over the column-major pixel order, zeros first.
  // Sum of counts == height * width.
  std::vector<std::uint32_t> counts;

  bool operator==(const RleMask&) const = default;
};

// Encodes a CV_8U mask (non-zero = inside). O(H*W).
RleMask EncodeMask(const cv::Mat& mask);
// Decodes to a CV_8U mask of 0/255 of size height x width. O(H*W). Runs
// beyond height*width are ignored; throws on a negative size.
cv::Mat DecodeMask(const RleMask& rle);
// Number of foreground pixels. O(#runs).
std::int64_t MaskArea(const RleMask& rle);

// pycocotools' compressed "counts" string (LEB128-like, 6 bits per char).
std::string CompressCounts(const std::vector<std::uint32_t>& counts);
// Inverse of CompressCounts; throws robohop::Error on a malformed string
// (also on a value or delta outside uint32). At most text.size() counts.
std::vector<std::uint32_t> DecompressCounts(const std::string& text);

// Checks that height and width are positive and within `limits`
// (max_mask_side, max_mask_pixels) and that the counts sum to height*width
// (overflow-checked, stopping at the first excess); throws robohop::Error
// naming `what` otherwise. Call it before decoding untrusted masks.
void ValidateRle(const RleMask& rle, const std::string& what, const InputLimits& limits = {});

}  // namespace robohop
