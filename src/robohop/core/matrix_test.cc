#include "robohop/core/matrix.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace robohop {
namespace {

TEST(NormalizeRows, UnitRowsForHugeTinyAndOrdinaryEntries) {
  Matrix m(3, 2);
  m << 3e38f, 3e38f, 1e-45f, 0.f, 3.f, 4.f;
  NormalizeRows(m);
  for (Eigen::Index i = 0; i < m.rows(); ++i) EXPECT_NEAR(m.row(i).norm(), 1.f, 1e-6f) << "row " << i;
  EXPECT_NEAR(m(2, 0), 0.6f, 1e-6f);
  EXPECT_NEAR(m(2, 1), 0.8f, 1e-6f);
}

TEST(NormalizeRows, ZeroAndNonFiniteRowsBecomeZero) {
  Matrix m(2, 2);
  m << 0.f, 0.f, std::numeric_limits<float>::quiet_NaN(), 1.f;
  NormalizeRows(m);
  EXPECT_EQ(m.cwiseAbs().maxCoeff(), 0.f);
}

// Rows without entries (maps without descriptors, e.g. planning-only test
// maps) are left as they are: the largest magnitude of an empty row is not
// defined (this crashed the planning tests' RandomMap(..., 0 dims, ...)).
TEST(NormalizeRows, RowsWithoutEntriesAreLeftAlone) {
  Matrix m(5, 0);
  NormalizeRows(m);
  EXPECT_EQ(m.rows(), 5);
  EXPECT_EQ(m.cols(), 0);
}

}  // namespace
}  // namespace robohop
