// Sizes robohop accepts from input files (importers, map files), checked
// before allocating, so that a small or malicious file cannot make robohop
// allocate gigabytes (issue 13, case 4). Every importer also checks what a
// header claims against the file's actual length; these are the absolute
// bounds on top. Raise them for unusually large inputs.
#pragma once

#include <cstdint>
#include <string>

namespace robohop {

struct InputLimits {
  // Largest side of a mask or map frame, pixels; in [1, 65536].
  int max_mask_side = 16384;
  // Largest mask or frame area, pixels (a decoded mask takes a byte per
  // pixel: 2^27 = 128 MiB); in [1, 2^32].
  std::int64_t max_mask_pixels = std::int64_t{1} << 27;
  // Largest number of values in one .npy array (float32 in memory: 2^28 =
  // 1 GiB); in [1, 2^34].
  std::int64_t max_npy_values = std::int64_t{1} << 28;
  // Largest JSON file read as a whole (COCO-RLE masks), bytes; its parsed
  // form takes several times more; in [1, 2^34].
  std::int64_t max_json_bytes = std::int64_t{1} << 28;

  bool IsValid(std::string* error) const;
};

}  // namespace robohop
