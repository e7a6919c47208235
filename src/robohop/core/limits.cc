#include "robohop/core/limits.h"

namespace robohop {
namespace {
bool InRange(std::int64_t v, std::int64_t lo, std::int64_t hi, const char* name, std::string* error) {
  if (v >= lo && v <= hi) return true;
  if (error)
    *error = std::string("InputLimits.") + name + " must be in [" + std::to_string(lo) + ", " +
             std::to_string(hi) + "], got " + std::to_string(v);
  return false;
}
}  // namespace

bool InputLimits::IsValid(std::string* error) const {
  constexpr std::int64_t k1 = 1;
  return InRange(max_mask_side, 1, 65536, "max_mask_side", error) &&
         InRange(max_mask_pixels, 1, k1 << 32, "max_mask_pixels", error) &&
         InRange(max_npy_values, 1, k1 << 34, "max_npy_values", error) &&
         InRange(max_json_bytes, 1, k1 << 34, "max_json_bytes", error);
}

}  // namespace robohop
