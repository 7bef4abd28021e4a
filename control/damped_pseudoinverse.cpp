#include "control/damped_pseudoinverse.hpp"

#include <Eigen/SVD>
#include <algorithm>

namespace cellguard::control {

Jacobian select_rows(const Jacobian& jacobian, const RowMask& rows) noexcept {
  Jacobian selected = jacobian;
  for (int r = 0; r < 6; ++r) {
    if (!rows[r]) selected.row(r).setZero();
  }
  return selected;
}

int count_rows(const RowMask& rows) noexcept {
  return static_cast<int>(std::count(rows.begin(), rows.end(), true));
}

void damped_pseudo_inverse(const Jacobian& selected, int rows, const DampingParams& damping,
                           DampedInverse& out) noexcept {
  out.rows = std::clamp(rows, 0, 6);
  if (out.rows == 0) {
    out.inverse.setZero();
    out.projector.setIdentity();
    out.smallest_singular = 0.0;
    out.lambda = 0.0;
    return;
  }
  // Fixed-size 6x6: JacobiSVD keeps everything on the stack. The zero rows only add zero singular values
  // after the `rows` meaningful ones (they are sorted in decreasing order).
  const Eigen::JacobiSVD<Jacobian> svd(selected, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();
  const double s_min = sigma[out.rows - 1];
  double lambda2 = 0.0;
  if (damping.threshold > 0.0 && s_min < damping.threshold) {
    const double ratio = s_min / damping.threshold;
    lambda2 = (1.0 - ratio * ratio) * damping.lambda_max * damping.lambda_max;
  }
  out.smallest_singular = s_min;
  out.lambda = std::sqrt(lambda2);

  // J^+ = V diag(s / (s^2 + l^2)) U^T and J^+ J = V diag(s^2 / (s^2 + l^2)) V^T.
  Eigen::Matrix<double, 6, 1> inverse_gain = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> projection_gain = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = 0; i < out.rows; ++i) {
    const double s = sigma[i];
    const double denominator = s * s + lambda2;
    if (denominator > 1e-300 && s > 0.0) {
      inverse_gain[i] = s / denominator;
      projection_gain[i] = s * s / denominator;
    }
  }
  const JointMatrix& v = svd.matrixV();
  const Eigen::Matrix<double, 6, 6>& u = svd.matrixU();
  out.inverse.noalias() = v * inverse_gain.asDiagonal() * u.transpose();
  out.projector.noalias() = -(v * projection_gain.asDiagonal() * v.transpose());
  out.projector.diagonal().array() += 1.0;
  // Rounding in U leaves traces in the columns of unused rows; they must not pass anything through.
  for (int r = 0; r < 6; ++r) {
    if (selected.row(r).isZero(0.0)) out.inverse.col(r).setZero();
  }
}

}  // namespace cellguard::control
