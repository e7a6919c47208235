#include "robohop/core/matrix.h"

namespace robohop {

void NormalizeRows(Matrix& m, float eps) {
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    const float n = m.row(i).norm();
    if (n > eps) m.row(i) /= n; else m.row(i).setZero();
  }
}

}  // namespace robohop
