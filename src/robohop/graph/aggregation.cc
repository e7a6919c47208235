#include "robohop/graph/aggregation.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "robohop/core/error.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace robohop {
namespace {

// GCC/Clang vector of 8 floats with 4-byte alignment (unaligned loads).
typedef float Float8 __attribute__((vector_size(32), aligned(4)));

// dst[c, c + 8 * kAcc) = w * sum of the rows inner[begin .. end) of `in`,
// accumulated in kAcc vector registers.
template <int kAcc>
__attribute__((always_inline)) inline void SumColumns(const int* inner, int begin, int end,
                                                      const float* in, std::ptrdiff_t d,
                                                      std::ptrdiff_t c, float w, float* dst) {
  Float8 acc[kAcc];
  for (int a = 0; a < kAcc; ++a) acc[a] = Float8{};
  for (int k = begin; k < end; ++k) {
    const float* src = in + inner[k] * d + c;
    for (int a = 0; a < kAcc; ++a) acc[a] += *reinterpret_cast<const Float8*>(src + 8 * a);
  }
  for (int a = 0; a < kAcc; ++a) *reinterpret_cast<Float8*>(dst + c + 8 * a) = acc[a] * w;
}

// out.row(i) = mean of in.row(j) over j in inner[outer[i] .. outer[i+1]).
template <int kAcc>
__attribute__((always_inline)) inline void AverageRowsImpl(const int* outer, const int* inner,
                                                           int n, const float* in, float* out,
                                                           std::ptrdiff_t d) {
  for (int i = 0; i < n; ++i) {
    const int begin = outer[i], end = outer[i + 1];
    const float w = 1.f / static_cast<float>(end - begin);
    float* dst = out + i * d;
    std::ptrdiff_t c = 0;
    for (; c + 8 * kAcc <= d; c += 8 * kAcc) SumColumns<kAcc>(inner, begin, end, in, d, c, w, dst);
    for (; c + 8 <= d; c += 8) SumColumns<1>(inner, begin, end, in, d, c, w, dst);
    for (; c < d; ++c) {
      float acc = 0.f;
      for (int k = begin; k < end; ++k) acc += in[inner[k] * d + c];
      dst[c] = acc * w;
    }
  }
}

// Raw pointers only, so the AVX2 build of the kernel shares no inline Eigen
// code with the rest of the library (no ODR or alignment mismatch).
__attribute__((target("avx2"))) void AverageRowsAvx2(const int* outer, const int* inner, int n,
                                                     const float* in, float* out,
                                                     std::ptrdiff_t d) {
  AverageRowsImpl<8>(outer, inner, n, in, out, d);  // 8 of 16 ymm registers
}

void AverageRowsGeneric(const int* outer, const int* inner, int n, const float* in, float* out,
                        std::ptrdiff_t d) {
  AverageRowsImpl<4>(outer, inner, n, in, out, d);  // 8 of 16 xmm registers
}

void AverageRows(const int* outer, const int* inner, int n, const float* in, float* out,
                 std::ptrdiff_t d) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  (avx2 ? AverageRowsAvx2 : AverageRowsGeneric)(outer, inner, n, in, out, d);
}

// An uninitialized n x d matrix whose pages the kernel may back with
// transparent huge pages (Linux, THP "madvise" mode): first-touch page faults
// on 4 KiB pages dominate the cost of these large outputs on some VMs.
Matrix UninitializedLarge(Eigen::Index n, Eigen::Index d) {
  Matrix m(n, d);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  const std::size_t bytes = static_cast<std::size_t>(m.size()) * sizeof(float);
  if (bytes >= 4 * kHuge) {
    const auto begin = reinterpret_cast<std::uintptr_t>(m.data());
    const std::uintptr_t lo = (begin + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t hi = (begin + bytes) & ~(kHuge - 1);
    if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advisory only
  }
#endif
  return m;
}

}  // namespace

std::vector<Matrix> Aggregate(const Matrix& h0, const std::vector<Edge>& edges, int layers) {
  std::vector<Matrix> above = AggregateLayers(h0, edges, layers);
  std::vector<Matrix> out;
  out.reserve(layers + 1);
  out.push_back(UninitializedLarge(h0.rows(), h0.cols()));
  out.back() = h0;
  for (Matrix& m : above) out.push_back(std::move(m));
  return out;
}

std::vector<Matrix> AggregateLayers(const Matrix& h0, const std::vector<Edge>& edges, int layers) {
  Require(layers >= 0, "Aggregate: layers must be >= 0 (got " + std::to_string(layers) + ")");
  const Eigen::Index n = h0.rows();
  Require(n < std::numeric_limits<int>::max() / 2, "Aggregate: too many nodes");
  std::vector<Matrix> out;
  out.reserve(layers);
  if (layers == 0) return out;

  // Row-normalized A + I in CSR: self loop first, then both directions of
  // every edge; repeated edges (and self loops) are merged, so each distinct
  // neighbour counts once whatever the edge list repeats.
  std::vector<int> outer(n + 1, 0);
  for (Eigen::Index i = 0; i < n; ++i) outer[i + 1] = 1;
  for (const Edge& e : edges) {
    if (e.source.value >= n || e.target.value >= n)  // message built only on failure
      throw Error("Aggregate: edge (" + std::to_string(e.source.value) + ", " +
                  std::to_string(e.target.value) + ") is out of range (" + std::to_string(n) +
                  " nodes)");
    if (e.source == e.target || e.type == EdgeType::kCrossSession) continue;
    ++outer[e.source.value + 1];
    ++outer[e.target.value + 1];
  }
  Require(static_cast<std::uint64_t>(n) + 2 * static_cast<std::uint64_t>(edges.size()) <
              static_cast<std::uint64_t>(std::numeric_limits<int>::max()),
          "Aggregate: too many edges");
  for (Eigen::Index i = 0; i < n; ++i) outer[i + 1] += outer[i];
  std::vector<int> inner(outer[n]);
  std::vector<int> cursor(outer.begin(), outer.end() - 1);
  for (Eigen::Index i = 0; i < n; ++i) inner[cursor[i]++] = static_cast<int>(i);
  for (const Edge& e : edges) {
    if (e.source == e.target || e.type == EdgeType::kCrossSession) continue;
    inner[cursor[e.source.value]++] = static_cast<int>(e.target.value);
    inner[cursor[e.target.value]++] = static_cast<int>(e.source.value);
  }
  // Sort and deduplicate each row, compacting in place. The row weights
  // 1 / |row| of D~^-1 (A + I) are applied by AverageRows.
  int write = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const int begin = outer[i], end = outer[i + 1];
    std::sort(inner.begin() + begin, inner.begin() + end);
    const int row_start = write;
    for (int k = begin; k < end; ++k)
      if (k == begin || inner[k] != inner[k - 1]) inner[write++] = inner[k];
    outer[i] = row_start;
  }
  outer[n] = write;
  inner.resize(write);

  for (int l = 0; l < layers; ++l) {
    Matrix next = UninitializedLarge(n, h0.cols());
    const Matrix& in = l == 0 ? h0 : out.back();
    AverageRows(outer.data(), inner.data(), static_cast<int>(n), in.data(), next.data(), h0.cols());
    out.push_back(std::move(next));
  }
  return out;
}

}  // namespace robohop
