#include "robohop/graph/dot_kernel.h"

#include <random>
#include <tuple>

#include <gtest/gtest.h>

#include "robohop/core/matrix.h"

namespace robohop {
namespace {

TEST(DotProducts, MatchesDoublePrecisionForAllShapes) {
  std::mt19937 rng(4);
  std::normal_distribution<float> g(0.f, 1.f);
  for (int ka : {1, 2, 3, 5})
    for (int kb : {1, 3, 4, 7})
      for (int d : {0, 1, 7, 8, 9, 64, 385}) {
        Matrix a(ka, d), b(kb, d);
        for (float& v : a.reshaped()) v = g(rng);
        for (float& v : b.reshaped()) v = g(rng);
        std::vector<float> s(ka * kb, -99.f);
        internal::DotProducts(a.data(), ka, b.data(), kb, d, s.data());
        for (int i = 0; i < ka; ++i)
          for (int j = 0; j < kb; ++j) {
            const double want = (a.row(i).cast<double>().dot(b.row(j).cast<double>()));
            EXPECT_NEAR(s[i * kb + j], want, 1e-4 * (1 + d)) << ka << "x" << kb << "x" << d;
          }
      }
}

// Shapes that exercise the SIMD kernels' full and partial register blocks
// (4 x 6 and 2 x 4 with every remainder), the prefetch of the next block,
// d % 16 tails, and the chunking of a large `a` (> 256 KiB).
TEST(DotProducts, MatchesDoublePrecisionForLargeShapes) {
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.f, 1.f);
  for (auto [ka, kb, d] : {std::tuple{50, 50, 384}, std::tuple{7, 23, 424}, std::tuple{4, 13, 16},
                           std::tuple{9, 31, 17}, std::tuple{400, 11, 385}, std::tuple{3, 100, 1}}) {
    Matrix a(ka, d), b(kb, d);
    for (float& v : a.reshaped()) v = g(rng);
    for (float& v : b.reshaped()) v = g(rng);
    for (auto kernel : {internal::DotKernel::kEigen, internal::DotKernel::kAvx2,
                        internal::DotKernel::kAvx512}) {
      if (!internal::DotKernelAvailable(kernel)) continue;  // this CPU lacks it
      std::vector<float> s(ka * kb, -99.f);
      internal::DotProductsWith(kernel, a.data(), ka, b.data(), kb, d, s.data());
      for (int i = 0; i < ka; ++i)
        for (int j = 0; j < kb; ++j) {
          const double want = a.row(i).cast<double>().dot(b.row(j).cast<double>());
          ASSERT_NEAR(s[i * kb + j], want, 1e-4 * (1 + d))
              << "kernel " << int(kernel) << ", " << ka << "x" << kb << "x" << d << " at " << i
              << "," << j;
        }
    }
  }
  EXPECT_TRUE(internal::DotKernelAvailable(internal::DotKernel::kEigen));
}

}  // namespace
}  // namespace robohop
