#include "robohop/core/matrix.h"

#include <cmath>

namespace robohop {

void NormalizeRows(Matrix& m, float eps) {
  if (m.cols() == 0) return;  // no entries: maxCoeff of an empty row is undefined
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    auto row = m.row(i);
    // Divided by its largest magnitude first, the row's squares can neither
    // overflow (entries of 3e38) nor underflow (entries of 1e-45).
    const float largest = row.cwiseAbs().maxCoeff();
    if (!std::isfinite(largest) || !(largest > eps)) {
      row.setZero();
      continue;
    }
    row /= largest;
    row /= row.norm();
  }
}

}  // namespace robohop
