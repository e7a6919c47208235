// Dense float matrices used for descriptors (row per node), and their helpers.
#pragma once

#include <Eigen/Core>

namespace robohop {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector = Eigen::VectorXf;

// Scales every row to unit l2 norm, without overflow or underflow (a row
// of 3e38s or of 1e-45s becomes a unit row). Rows whose largest magnitude is
// <= eps (by default: all-zero rows) or that hold a NaN or infinity become
// zero; callers that must not accept those check first.
void NormalizeRows(Matrix& m, float eps = 0.f);

}  // namespace robohop
