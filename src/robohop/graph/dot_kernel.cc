#include "robohop/graph/dot_kernel.h"

#include <algorithm>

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
// Loop order of both SIMD kernels: a block of C rows of b (a few KiB, kept
// in L1) is dotted with every block of R rows of a (kept in L2: `a` is
// processed in chunks of at most kChunkBytes), so b, the large operand in
// retrieval, streams from memory once instead of once per block of a.
constexpr std::ptrdiff_t kChunkBytes = 256 * 1024;

template <class Kernel>
inline void Tiled(const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb,
                  std::ptrdiff_t d, float* s, Kernel kernel) {
  const std::ptrdiff_t chunk =
      std::max<std::ptrdiff_t>(8, kChunkBytes / std::max<std::ptrdiff_t>(1, d * 4));
  for (std::ptrdiff_t i0 = 0; i0 < ka; i0 += chunk)
    kernel(a + i0 * d, std::min(chunk, ka - i0), b, kb, d, s + i0 * kb);
}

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

// All rows of a (ka of them) against the C rows of b starting at b.
template <int C>
__attribute__((target("avx2,fma"), always_inline)) inline void ColumnBlock(
    const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb, std::ptrdiff_t d,
    float* s) {
  std::ptrdiff_t i = 0;
  for (; i + 2 <= ka; i += 2) Block<2, C>(a + i * d, b, d, s + i * kb, kb);
  if (i < ka) Block<1, C>(a + i * d, b, d, s + i * kb, kb);
}

__attribute__((target("avx2,fma"))) void ChunkAvx2(const float* a, std::ptrdiff_t ka,
                                                   const float* b, std::ptrdiff_t kb,
                                                   std::ptrdiff_t d, float* s) {
  std::ptrdiff_t j = 0;
  for (; j + 4 <= kb; j += 4) ColumnBlock<4>(a, ka, b + j * d, kb, d, s + j);
  for (; j < kb; ++j) ColumnBlock<1>(a, ka, b + j * d, kb, d, s + j);
}

void DotProductsAvx2(const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb,
                     std::ptrdiff_t d, float* s) {
  Tiled(a, ka, b, kb, d, s, ChunkAvx2);
}

// AVX-512: R x C blocks of 16-lane accumulators (4 x 6 = 24 of the 32 zmm
// registers), a masked load for the d % 16 tail (no scalar loop), and the
// horizontal sums of 8 accumulators at a time by a transpose-and-add tree.
#define ROBOHOP_AVX512 __attribute__((target("avx512f,avx2,fma"), always_inline)) inline

// The 8-lane vector of the sums of lanes i and i + 8. (Through memory: GCC
// 12's 512-to-256-bit extract intrinsics trip -Wmaybe-uninitialized; the
// compiler turns this into register moves.)
ROBOHOP_AVX512 __m256 Fold(__m512 v) {
  alignas(64) float t[16];
  _mm512_store_ps(t, v);
  return _mm256_add_ps(_mm256_load_ps(t), _mm256_load_ps(t + 8));
}

// [sum(v0), ..., sum(v7)] for eight 8-lane vectors.
ROBOHOP_AVX512 __m256 Sum8(const __m256* v) {
  const __m256 h01 = _mm256_hadd_ps(v[0], v[1]), h23 = _mm256_hadd_ps(v[2], v[3]);
  const __m256 h45 = _mm256_hadd_ps(v[4], v[5]), h67 = _mm256_hadd_ps(v[6], v[7]);
  const __m256 h0123 = _mm256_hadd_ps(h01, h23), h4567 = _mm256_hadd_ps(h45, h67);
  return _mm256_add_ps(_mm256_permute2f128_ps(h0123, h4567, 0x20),
                       _mm256_permute2f128_ps(h0123, h4567, 0x31));
}

// With kPrefetch, also prefetches the C rows of b that follow this block's
// (the next block's operand), one cache line per row and step, so that
// streaming b from memory overlaps the arithmetic.
template <int R, int C, bool kPrefetch = false>
ROBOHOP_AVX512 void Block512(const float* a, const float* b, std::ptrdiff_t d, float* s,
                             std::ptrdiff_t kb) {
  constexpr int kGroups = (R * C + 7) / 8;
  __m512 acc[R * C];
  for (int t = 0; t < R * C; ++t) acc[t] = _mm512_setzero_ps();
  std::ptrdiff_t k = 0;
  for (; k + 16 <= d; k += 16) {
    if constexpr (kPrefetch)
      for (int c = 0; c < C; ++c)
        _mm_prefetch(reinterpret_cast<const char*>(b + (C + c) * d + k), _MM_HINT_T0);
    __m512 av[R];
    for (int r = 0; r < R; ++r) av[r] = _mm512_loadu_ps(a + r * d + k);
    for (int c = 0; c < C; ++c) {
      const __m512 bv = _mm512_loadu_ps(b + c * d + k);
      for (int r = 0; r < R; ++r) acc[r * C + c] = _mm512_fmadd_ps(av[r], bv, acc[r * C + c]);
    }
  }
  if (k < d) {
    const __mmask16 m = static_cast<__mmask16>((1u << (d - k)) - 1);
    __m512 av[R];
    for (int r = 0; r < R; ++r) av[r] = _mm512_maskz_loadu_ps(m, a + r * d + k);
    for (int c = 0; c < C; ++c) {
      const __m512 bv = _mm512_maskz_loadu_ps(m, b + c * d + k);
      for (int r = 0; r < R; ++r) acc[r * C + c] = _mm512_fmadd_ps(av[r], bv, acc[r * C + c]);
    }
  }
  alignas(32) float sums[kGroups * 8];
  for (int g = 0; g < kGroups; ++g) {
    __m256 folded[8];
    for (int t = 0; t < 8; ++t)
      folded[t] = g * 8 + t < R * C ? Fold(acc[g * 8 + t]) : _mm256_setzero_ps();
    _mm256_store_ps(sums + 8 * g, Sum8(folded));
  }
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) s[r * kb + c] = sums[r * C + c];
}

// kPrefetch: another block of C rows of b follows this one.
template <int C, bool kPrefetch = false>
ROBOHOP_AVX512 void ColumnBlock512(const float* a, std::ptrdiff_t ka, const float* b,
                                   std::ptrdiff_t kb, std::ptrdiff_t d, float* s) {
  std::ptrdiff_t i = 0;
  if (kPrefetch && ka >= 4) {
    Block512<4, C, kPrefetch>(a, b, d, s, kb);
    i = 4;
  }
  for (; i + 4 <= ka; i += 4) Block512<4, C>(a + i * d, b, d, s + i * kb, kb);
  switch (ka - i) {
    case 3: Block512<3, C>(a + i * d, b, d, s + i * kb, kb); break;
    case 2: Block512<2, C>(a + i * d, b, d, s + i * kb, kb); break;
    case 1: Block512<1, C>(a + i * d, b, d, s + i * kb, kb); break;
    default: break;
  }
}

__attribute__((target("avx512f,avx2,fma"))) void ChunkAvx512(const float* a, std::ptrdiff_t ka,
                                                             const float* b, std::ptrdiff_t kb,
                                                             std::ptrdiff_t d, float* s) {
  std::ptrdiff_t j = 0;
  for (; j + 12 <= kb; j += 6) ColumnBlock512<6, true>(a, ka, b + j * d, kb, d, s + j);
  for (; j + 6 <= kb; j += 6) ColumnBlock512<6>(a, ka, b + j * d, kb, d, s + j);
  const float* bj = b + j * d;
  switch (kb - j) {
    case 5: ColumnBlock512<5>(a, ka, bj, kb, d, s + j); break;
    case 4: ColumnBlock512<4>(a, ka, bj, kb, d, s + j); break;
    case 3: ColumnBlock512<3>(a, ka, bj, kb, d, s + j); break;
    case 2: ColumnBlock512<2>(a, ka, bj, kb, d, s + j); break;
    case 1: ColumnBlock512<1>(a, ka, bj, kb, d, s + j); break;
    default: break;
  }
}
#undef ROBOHOP_AVX512

void DotProductsAvx512(const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb,
                       std::ptrdiff_t d, float* s) {
  Tiled(a, ka, b, kb, d, s, ChunkAvx512);
}
#endif

}  // namespace

bool DotKernelAvailable(DotKernel kernel) {
#if ROBOHOP_HAVE_AVX2_KERNEL
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  static const bool avx512 = avx2 && __builtin_cpu_supports("avx512f");
  if (kernel == DotKernel::kAvx2) return avx2;
  if (kernel == DotKernel::kAvx512) return avx512;
#else
  if (kernel != DotKernel::kEigen) return false;
#endif
  return true;
}

void DotProductsWith(DotKernel kernel, const float* a, std::ptrdiff_t ka, const float* b,
                     std::ptrdiff_t kb, std::ptrdiff_t d, float* s) {
  if (ka == 0 || kb == 0) return;
  if (!DotKernelAvailable(kernel)) kernel = DotKernel::kEigen;
#if ROBOHOP_HAVE_AVX2_KERNEL
  if (kernel == DotKernel::kAvx512) return DotProductsAvx512(a, ka, b, kb, d, s);
  if (kernel == DotKernel::kAvx2) return DotProductsAvx2(a, ka, b, kb, d, s);
#endif
  DotProductsEigen(a, ka, b, kb, d, s);
}

void DotProducts(const float* a, std::ptrdiff_t ka, const float* b, std::ptrdiff_t kb,
                 std::ptrdiff_t d, float* s) {
  static const DotKernel best = DotKernelAvailable(DotKernel::kAvx512) ? DotKernel::kAvx512
                                : DotKernelAvailable(DotKernel::kAvx2) ? DotKernel::kAvx2
                                                                       : DotKernel::kEigen;
  DotProductsWith(best, a, ka, b, kb, d, s);
}

}  // namespace robohop::internal
