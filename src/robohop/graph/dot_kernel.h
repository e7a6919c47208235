// Internal: the similarity kernel of Eq. 1 (not part of the public API).
#pragma once

#include <cstddef>

namespace robohop::internal {

// s[i * kb + j] = dot(a_i, b_j) for row-major a (ka x d) and b (kb x d), rows
// contiguous. The fastest kernel the CPU has, chosen at run time: AVX-512F,
// else AVX2+FMA, else Eigen's GEMM. The SIMD kernels stream b once (a block
// of b rows against every row of a, `a` in L2-sized chunks), which is what
// makes retrieval against a large map compute-bound. O(ka * kb * d).
void DotProducts(const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb,
                 std::ptrdiff_t d, float* s);

enum class DotKernel { kEigen, kAvx2, kAvx512 };
// Whether this build and CPU can run `kernel`.
bool DotKernelAvailable(DotKernel kernel);
// DotProducts with a given kernel (for tests and benchmarks); falls back to
// kEigen when the kernel is unavailable.
void DotProductsWith(DotKernel kernel, const float* a, std::ptrdiff_t ka, const float* b,
                     std::ptrdiff_t kb, std::ptrdiff_t d, float* s);

}  // namespace robohop::internal
