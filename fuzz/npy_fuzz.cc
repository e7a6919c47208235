// Fuzzes the .npy reader (descriptor import) with arbitrary file bytes.
#include <cstdint>

#include "fuzz_input.h"
#include "robohop/core/limits.h"
#include "robohop/description/describer.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = robohop::fuzz::WriteInput(data, size, ".npy");
  robohop::fuzz::ExpectOnlyRobohopErrors([&] {
    robohop::InputLimits limits;
    limits.max_npy_values = std::int64_t{1} << 20;
    const robohop::Matrix m = robohop::ReadNpy(path, limits);
    if (m.size() > limits.max_npy_values) __builtin_trap();
  });
  return 0;
}
