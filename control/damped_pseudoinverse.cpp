#include "control/damped_pseudoinverse.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>

namespace cellguard::control {
namespace {

// The used rows alone (at most six), and their Gram matrix J J^T: fixed maximum sizes, no allocation.
using CompactRows = Eigen::Matrix<double, Eigen::Dynamic, kNumJoints, Eigen::RowMajor, 6, kNumJoints>;
using CompactGram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
using CompactInverse = Eigen::Matrix<double, kNumJoints, Eigen::Dynamic, 0, kNumJoints, 6>;

// The eigenvalues of J J^T carry the squared singular values with an absolute error of about
// eps * s_max^2, so s_min comes out to full precision only well away from a singularity. Below this ratio
// s_min / s_max the SVD takes over.
constexpr double kGramSingularRatio = 1e-2;

// lambda^2 for the smallest singular value (see DampingParams).
double damping_squared(double s_min, const DampingParams& damping) noexcept {
  if (damping.threshold > 0.0 && s_min < damping.threshold) {
    const double ratio = s_min / damping.threshold;
    return (1.0 - ratio * ratio) * damping.lambda_max * damping.lambda_max;
  }
  return 0.0;
}

// J^+ = J^T (J J^T + lambda^2 I)^-1 and N = I - J^+ J from the used rows. False (out untouched) near a
// singularity or when the rows do not match `rows`: the SVD handles those.
bool gram_inverse(const Jacobian& selected, int rows, const DampingParams& damping,
                  DampedInverse& out) noexcept {
  std::array<int, 6> used{};
  int count = 0;
  for (int r = 0; r < 6; ++r) {
    if (!selected.row(r).isZero(0.0)) used[count++] = r;
  }
  // Fewer non-zero rows than tasks rows: a zero singular value, the singular case.
  if (count == 0 || count != rows) return false;
  CompactRows j(count, kNumJoints);
  for (int i = 0; i < count; ++i) j.row(i) = selected.row(used[i]);
  CompactGram gram(count, count);
  gram.noalias() = j * j.transpose();
  const Eigen::SelfAdjointEigenSolver<CompactGram> eigen(gram, Eigen::EigenvaluesOnly);
  if (eigen.info() != Eigen::Success) return false;
  const double s_min2 = eigen.eigenvalues()[0];  // ascending
  const double s_max2 = eigen.eigenvalues()[count - 1];
  if (!(s_min2 >= kGramSingularRatio * kGramSingularRatio * s_max2)) return false;
  const double s_min = std::sqrt(s_min2);
  const double lambda2 = damping_squared(s_min, damping);
  gram.diagonal().array() += lambda2;
  const Eigen::LLT<CompactGram> llt(gram);
  if (llt.info() != Eigen::Success) return false;
  // (G^-1 J)^T = J^T G^-1, G symmetric.
  CompactInverse inverse(kNumJoints, count);
  inverse.noalias() = llt.solve(j).transpose();
  out.inverse.setZero();
  for (int i = 0; i < count; ++i) out.inverse.col(used[i]) = inverse.col(i);
  out.projector.noalias() = -(inverse * j);
  out.projector.diagonal().array() += 1.0;
  out.smallest_singular = s_min;
  out.lambda = std::sqrt(lambda2);
  return true;
}

void svd_inverse(const Jacobian& selected, const DampingParams& damping, DampedInverse& out) noexcept {
  // Fixed-size 6x6: JacobiSVD keeps everything on the stack. The zero rows only add zero singular values
  // after the `rows` meaningful ones (they are sorted in decreasing order).
  const Eigen::JacobiSVD<Jacobian> svd(selected, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();
  const double s_min = sigma[out.rows - 1];
  const double lambda2 = damping_squared(s_min, damping);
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

}  // namespace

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
  // The Gram form costs a small symmetric eigenvalue problem and a Cholesky solve instead of a 6x6 SVD;
  // both give the same inverse to rounding where the Gram form is used.
  if (!gram_inverse(selected, out.rows, damping, out)) svd_inverse(selected, damping, out);
}

}  // namespace cellguard::control
