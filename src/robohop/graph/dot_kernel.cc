#include "robohop/graph/dot_kernel.h"

#include <Eigen/Core>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define ROBOHOP_HAVE_AVX2_KERNEL 1
#endif

namespace robohop::internal {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void DotProductsEigen(const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb,
                      std::ptrdiff_t d, float* s) {
  Eigen::Map<const RowMajor> am(a, ka, d), bm(b, kb, d);
  Eigen::Map<RowMajor> sm(s, ka, kb);
  sm.noalias() = am * bm.transpose();
}

#if ROBOHOP_HAVE_AVX2_KERNEL
// Compiled for AVX2+FMA only here, with raw pointers and intrinsics: no
// Eigen code is instantiated with different SIMD flags.
__attribute__((target("avx2,fma"))) inline float HorizontalSum(__m256 v) {
  const __m128 lo = _mm256_castps256_ps128(v), hi = _mm256_extractf128_ps(v, 1);
  __m128 x = _mm_add_ps(lo, hi);
  x = _mm_add_ps(x, _mm_movehl_ps(x, x));
  x = _mm_add_ss(x, _mm_shuffle_ps(x, x, 0x55));
  return _mm_cvtss_f32(x);
}

// Dot products of rows a[0..R) with rows b[0..C) (R <= 2, C <= 4 at compile
// time), 8 lanes at a time, then a scalar tail over d % 8 columns.
template <int R, int C>
__attribute__((target("avx2,fma"), always_inline)) inline void Block(
    const float* a, const float* b, std::ptrdiff_t d, float* s, std::ptrdiff_t kb) {
  __m256 acc[R][C];
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) acc[r][c] = _mm256_setzero_ps();
  std::ptrdiff_t k = 0;
  for (; k + 8 <= d; k += 8) {
    __m256 av[R];
    for (int r = 0; r < R; ++r) av[r] = _mm256_loadu_ps(a + r * d + k);
    for (int c = 0; c < C; ++c) {
      const __m256 bv = _mm256_loadu_ps(b + c * d + k);
      for (int r = 0; r < R; ++r) acc[r][c] = _mm256_fmadd_ps(av[r], bv, acc[r][c]);
    }
  }
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      float sum = HorizontalSum(acc[r][c]);
      for (std::ptrdiff_t t = k; t < d; ++t) sum += a[r * d + t] * b[c * d + t];
      s[r * kb + c] = sum;
    }
}

template <int R>
__attribute__((target("avx2,fma"), always_inline)) inline void RowBlock(
    const float* a, const float* b, std::ptrdiff_t kb, std::ptrdiff_t d, float* s) {
  std::ptrdiff_t j = 0;
  for (; j + 4 <= kb; j += 4) Block<R, 4>(a, b + j * d, d, s + j, kb);
  for (; j < kb; ++j) Block<R, 1>(a, b + j * d, d, s + j, kb);
}

__attribute__((target("avx2,fma"))) void DotProductsAvx2(const float* a, std::ptrdiff_t ka,
                                                         const float* b, std::ptrdiff_t kb,
                                                         std::ptrdiff_t d, float* s) {
  std::ptrdiff_t i = 0;
  for (; i + 2 <= ka; i += 2) RowBlock<2>(a + i * d, b, kb, d, s + i * kb);
  for (; i < ka; ++i) RowBlock<1>(a + i * d, b, kb, d, s + i * kb);
}
#endif

}  // namespace

void DotProducts(const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb,
                 std::ptrdiff_t d, float* s) {
  if (ka == 0 || kb == 0) return;
#if ROBOHOP_HAVE_AVX2_KERNEL
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx2) return DotProductsAvx2(a, ka, b, kb, d, s);
#endif
  DotProductsEigen(a, ka, b, kb, d, s);
}

}  // namespace robohop::internal
