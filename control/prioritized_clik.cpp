#include "control/prioritized_clik.hpp"

#include <algorithm>

namespace cellguard::control {
namespace {

void bound_norm(Eigen::Ref<Vector3> v, double limit) noexcept {
  const double norm = v.norm();
  if (norm > limit && norm > 0.0) v *= limit / norm;
}

TaskVector select(const TaskVector& v, const RowMask& rows) noexcept {
  TaskVector out;
  for (int r = 0; r < 6; ++r) out[r] = rows[r] ? v[r] : 0.0;
  return out;
}

}  // namespace

TaskVector bounded_correction(const TaskVector& error, const RowMask& rows, double gain, double max_linear,
                              double max_angular) noexcept {
  TaskVector correction = gain * select(error, rows);
  bound_norm(correction.head<3>(), std::max(0.0, max_linear));
  bound_norm(correction.tail<3>(), std::max(0.0, max_angular));
  return correction;
}

void PrioritizedClik::compute(const ClikParams& params, const ClikInput& input, ClikOutput& out) noexcept {
  RowMask both{};
  for (int r = 0; r < 6; ++r) both[r] = params.high_rows[r] || params.low_rows[r];

  const int low_count = count_rows(params.low_rows);
  damped_pseudo_inverse(select_rows(input.jacobian, params.high_rows), count_rows(params.high_rows),
                        params.damping, high_);
  damped_pseudo_inverse(select_rows(input.jacobian, both), count_rows(both), params.damping, combined_);

  const TaskVector high_rate =
      select(input.velocity, params.high_rows) +
      bounded_correction(input.error, params.high_rows, params.k_high, params.max_linear_correction,
                         params.max_angular_correction);
  TaskVector low_rate = select(input.velocity, params.low_rows) +
                        bounded_correction(input.error, params.low_rows, params.k_low,
                                           params.max_linear_correction, params.max_angular_correction);
  const JointVector qd_high = high_.inverse * high_rate;
  if (params.low_form == LowPriorityForm::kProjected) {
    const Jacobian low_jacobian = select_rows(input.jacobian, params.low_rows);
    const Jacobian projected = low_jacobian * high_.projector;
    damped_pseudo_inverse(projected, low_count, params.damping, low_);
    low_rate -= low_jacobian * qd_high;  // what the high task already does to the low rows
  } else {
    damped_pseudo_inverse(select_rows(input.jacobian, params.low_rows), low_count, params.damping, low_);
  }
  const JointVector qd_low = low_.inverse * low_rate;
  out.qd_task = qd_high + input.f * (high_.projector * qd_low);

  // f N_m + (1 - f) N_Hm with N_m = (1 - m) I + m N and N_Hm = (1 - m) I + m N_H.
  const double m = input.m;
  const double f = input.f;
  JointMatrix evasion_projector = (m * f) * combined_.projector + (m * (1.0 - f)) * high_.projector;
  evasion_projector.diagonal().array() += 1.0 - m;
  out.qd = m * out.qd_task + evasion_projector * input.evasion;
  out.high_smallest_singular = high_.smallest_singular;
  out.low_smallest_singular = low_.smallest_singular;
}

}  // namespace cellguard::control
