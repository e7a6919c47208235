// Internal: the similarity kernel of Eq. 1 (not part of the public API).
#pragma once

#include <cstddef>

namespace robohop::internal {

// s[i * kb + j] = dot(a_i, b_j) for row-major a (ka x d) and b (kb x d), rows
// contiguous. An AVX2+FMA kernel when the CPU has it (chosen at run time),
// Eigen's GEMM otherwise. O(ka * kb * d).
void DotProducts(const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb,
                 std::ptrdiff_t d, float* s);

}  // namespace robohop::internal
