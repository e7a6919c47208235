#include "robohop/graph/dot_kernel.h"

#include <random>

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

}  // namespace
}  // namespace robohop
