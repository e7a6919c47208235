// Fuzzes the COCO-RLE JSON importer (SAM/FastSAM masks) with arbitrary
// file bytes, for a 48x64 image.
#include <cstdint>

#include "fuzz_input.h"
#include "robohop/core/limits.h"
#include "robohop/segmentation/segmenter.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = robohop::fuzz::WriteInput(data, size, ".json");
  robohop::fuzz::ExpectOnlyRobohopErrors([&] {
    robohop::InputLimits limits;
    limits.max_mask_pixels = std::int64_t{1} << 22;
    limits.max_mask_side = 4096;
    const auto segments = robohop::ReadCocoRleMasks(path, 48, 64, limits);
    for (const auto& s : segments) {
      if (s.mask.height != 48 || s.mask.width != 64) __builtin_trap();
      if (s.area != robohop::MaskArea(s.mask)) __builtin_trap();
    }
  });
  return 0;
}
