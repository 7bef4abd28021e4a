#pragma once

// The wire's joint arrays (orca::JointVector, std::array) and the control layer's Eigen vectors hold the
// same six values in the same order; these convert at the boundary. Header-only so that the ORCA library
// itself stays free of Eigen; whoever includes it links cellguard_control.
#include "control/types.hpp"
#include "drivers/orca/samples.hpp"

namespace cellguard::orca {

static_assert(kJoints == static_cast<std::size_t>(control::kNumJoints));

inline control::JointVector to_control(const JointVector& v) noexcept {
  control::JointVector out;
  for (int i = 0; i < control::kNumJoints; ++i) out[i] = v[static_cast<std::size_t>(i)];
  return out;
}

inline JointVector to_wire(const control::JointVector& v) noexcept {
  JointVector out{};
  for (int i = 0; i < control::kNumJoints; ++i) out[static_cast<std::size_t>(i)] = v[i];
  return out;
}

}  // namespace cellguard::orca
