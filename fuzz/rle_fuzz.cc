// Fuzzes the COCO RLE counts decoder and mask decoding: the first 4 bytes
// are the mask's height and width (2 bytes each), the rest the compressed
// counts string as stored in map files and SAM's JSON.
#include <cstdint>
#include <string>

#include "fuzz_input.h"
#include "robohop/core/limits.h"
#include "robohop/core/rle.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  robohop::RleMask rle;
  rle.height = data[0] | (data[1] << 8);
  rle.width = data[2] | (data[3] << 8);
  const std::string text(reinterpret_cast<const char*>(data + 4), size - 4);
  robohop::fuzz::ExpectOnlyRobohopErrors([&] {
    rle.counts = robohop::DecompressCounts(text);
    robohop::InputLimits limits;
    limits.max_mask_pixels = std::int64_t{1} << 22;  // keep each run fast
    robohop::ValidateRle(rle, "fuzz input", limits);
    const cv::Mat mask = robohop::DecodeMask(rle);
    // Round trip: what decodes must encode back to the same mask.
    const robohop::RleMask again = robohop::EncodeMask(mask);
    if (robohop::MaskArea(again) != cv::countNonZero(mask)) __builtin_trap();
    if (robohop::DecompressCounts(robohop::CompressCounts(again.counts)) != again.counts) {
      __builtin_trap();
    }
  });
  return 0;
}
