#pragma once

#include <array>

#include "control/kinematics.hpp"
#include "control/types.hpp"
#include "control/wire_model.hpp"

// Evasive motion (paper Sec. IV-A): each link's CDF vector of eq. (8) acts as a virtual force at both
// endpoints of that link, eqs. (14)(15); a mass-damper admittance filter turns the resulting virtual joint
// torques into evasive joint rates, eq. (16). Allocation-free.
namespace cellguard::control {

// Eqs. (14)(15): sigma = sum over links of J_p(a)^T F + J_p(b)^T F, with a and b the endpoints of the link's
// wire-model segment (the link's frame origin and the next frame's origin) and J_p the linear rows of the
// Jacobian of that point as a point of the link. `data` and `segments` are at the measured state. A link
// without a segment of its own (a frame dropped as coincident) takes its frame origin and the next frame's
// origin.
JointVector virtual_torques(const KinematicsData& data, const WireModel& wire, const WireSegments& segments,
                            const std::array<Vector3, kNumFrames>& link_vector) noexcept;

// Eq. (16) per joint, M qdd0 + D qd0 = sigma, discretised exactly for sigma held over the period (zero-order
// hold): qd0[k+1] = a qd0[k] + (1 - a) sigma / D, a = exp(-D T / M). M = 0 is a pure damper (a = 0). A joint
// whose damping is not > 0 gets no evasive rate (the configuration is validated to exclude this).
JointVector admittance_step(const JointVector& qd0, const JointVector& sigma, const JointVector& mass,
                            const JointVector& damping, double period_s) noexcept;

// Where evasion may take the arm: a joint's evasive rate is cut to zero where it would drive the joint
// within `margin` of its position limits, or farther than `max_offset` from the configuration the task had
// when it was last fully held (`anchor`). Moving back is always allowed. The bound keeps evasion from
// folding the arm until its own spots see its links inside the minimum range.
struct EvasionBounds {
  JointVector lower = JointVector::Constant(-1.0);  // rad, position limits
  JointVector upper = JointVector::Constant(1.0);
  double margin = 0.1;                                  // rad kept from the limits
  JointVector max_offset = JointVector::Constant(0.6);  // rad from the anchor
};

JointVector bound_evasion(const JointVector& qd_evasion, const JointVector& q, const JointVector& anchor,
                          const EvasionBounds& bounds) noexcept;

}  // namespace cellguard::control
