#pragma once

#include <cstdint>

#include "control/damped_pseudoinverse.hpp"
#include "control/types.hpp"

// The prioritised closed-loop inverse kinematics of the paper, eqs. (17)(18)(20)(22) combined:
//   qd      = m qd_task + (f N_m + (1 - f) N_Hm) qd0
//   qd_task = qd_H + f N_H qd_L
//   qd_H    = J_H^+ (xd_H + K_H e_H)
//   N_m = I - m J^+ J (J: the rows of both tasks), N_Hm = I - m J_H^+ J_H, N_H = I - J_H^+ J_H
// with damped pseudo-inverses. The tasks are subsets of the six TCP Jacobian rows (vx vy vz wx wy wz).
// The low-priority rate qd_L comes in two forms (LowPriorityForm).
namespace cellguard::control {

enum class LowPriorityForm : std::uint8_t {
  // qd_L = (J_L N_H)^+ (xd_L + K_L e_L - J_L qd_H): the classic task-priority solution. With f = 1 the low
  // task is met exactly wherever it does not conflict with the high one, also along moving references.
  kProjected,
  // qd_L = J_L^+ (xd_L + K_L e_L), literally eq. (20): the projection N_H scales and turns this rate, so the
  // low task converges only slowly and lags moving references (the paper notes the residual error).
  kPaper,
};

struct ClikParams {
  LowPriorityForm low_form = LowPriorityForm::kProjected;
  RowMask high_rows{true, true, true, false, false, false};
  RowMask low_rows{false, false, false, true, true, true};
  double k_high = 1.0;  // 1/s
  double k_low = 10.0;  // 1/s
  DampingParams damping;
  // Bounds on the feedback terms |K e| of each task, linear rows (m/s) and angular rows (rad/s) separately.
  // After a release the error of the released task can be large (the orientation drifts freely while only
  // the position is kept); the bound makes its return a ramp at this rate instead of a jump of K e.
  double max_linear_correction = 0.25;
  double max_angular_correction = 0.5;
};

struct ClikInput {
  Jacobian jacobian = Jacobian::Zero();       // TCP Jacobian at the commanded joint positions
  TaskVector error = TaskVector::Zero();      // [x_d - x; orientation error], commanded pose
  TaskVector velocity = TaskVector::Zero();   // reference velocity [v_d; w_d]
  JointVector evasion = JointVector::Zero();  // qd0 of eq. (16)
  double m = 1.0;
  double f = 1.0;
};

struct ClikOutput {
  JointVector qd = JointVector::Zero();       // eq. (22)
  JointVector qd_task = JointVector::Zero();  // eq. (20)
  double high_smallest_singular = 0.0;
  double low_smallest_singular = 0.0;
};

// Holds the pseudo-inverse buffers (no meaning across calls). Allocation-free.
class PrioritizedClik {
 public:
  void compute(const ClikParams& params, const ClikInput& input, ClikOutput& out) noexcept;

  const DampedInverse& high() const noexcept { return high_; }
  // J_L N_H (kProjected) or J_L (kPaper).
  const DampedInverse& low() const noexcept { return low_; }
  const DampedInverse& combined() const noexcept { return combined_; }

 private:
  DampedInverse high_;
  DampedInverse low_;
  DampedInverse combined_;
};

// K e restricted to `rows`, with its linear and its angular part each bounded in norm.
TaskVector bounded_correction(const TaskVector& error, const RowMask& rows, double gain, double max_linear,
                              double max_angular) noexcept;

}  // namespace cellguard::control
