#pragma once

#include <array>

#include "control/types.hpp"

// Singularity-robust (damped least-squares) pseudo-inverse of a task Jacobian made of a subset of the six
// TCP Jacobian rows, and its null-space projector. Fixed-size storage throughout: no allocation.
namespace cellguard::control {

using JointMatrix = Eigen::Matrix<double, kNumJoints, kNumJoints>;
using TaskVector = Eigen::Matrix<double, 6, 1>;            // vx vy vz wx wy wz
using TaskInverse = Eigen::Matrix<double, kNumJoints, 6>;  // maps task rows to joint rates
using RowMask = std::array<bool, 6>;                       // which task rows are used

// Damping grows as the smallest singular value of the selected rows falls below `threshold`:
// lambda^2 = (1 - (s_min / threshold)^2) lambda_max^2 below it, 0 above (the pseudo-inverse is exact there).
struct DampingParams {
  double lambda_max = 0.05;
  double threshold = 0.05;
};

struct DampedInverse {
  TaskInverse inverse = TaskInverse::Zero();        // J^+; columns of unused rows are zero
  JointMatrix projector = JointMatrix::Identity();  // N = I - J^+ J
  double smallest_singular = 0.0;                   // of the selected rows (0 when no row is selected)
  double lambda = 0.0;                              // damping applied
  int rows = 0;                                     // number of selected rows
};

// The Jacobian with the unused rows set to zero.
Jacobian select_rows(const Jacobian& jacobian, const RowMask& rows) noexcept;

int count_rows(const RowMask& rows) noexcept;

// `selected` has zero rows for the unused task rows (see select_rows); `rows` is the number of used ones.
// With no row selected the inverse is zero and the projector the identity.
void damped_pseudo_inverse(const Jacobian& selected, int rows, const DampingParams& damping,
                           DampedInverse& out) noexcept;

}  // namespace cellguard::control
