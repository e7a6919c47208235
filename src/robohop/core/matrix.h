// Dense float matrices used for descriptors (row per node), and their helpers.
#pragma once

#include <Eigen/Core>

namespace robohop {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector = Eigen::VectorXf;

// Scales every row to unit l2 norm (rows of norm < eps are left as zero).
void NormalizeRows(Matrix& m, float eps = 1e-12f);

}  // namespace robohop
