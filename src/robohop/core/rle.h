// Binary masks as COCO-style run-length encodings (column-major runs that
// start with a run of zeros), the format pycocotools and SAM's automatic mask
// generator write ("coco_rle" output mode).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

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
// Decodes to a CV_8U mask of 0/255 of size height x width. O(H*W).
cv::Mat DecodeMask(const RleMask& rle);
// Number of foreground pixels. O(#runs).
std::int64_t MaskArea(const RleMask& rle);

// pycocotools' compressed "counts" string (LEB128-like, 6 bits per char).
std::string CompressCounts(const std::vector<std::uint32_t>& counts);
// Inverse of CompressCounts; throws robohop::Error on a malformed string.
std::vector<std::uint32_t> DecompressCounts(const std::string& text);

// Checks that counts sum to height*width; throws robohop::Error naming
// `what` otherwise.
void ValidateRle(const RleMask& rle, const std::string& what);

}  // namespace robohop
