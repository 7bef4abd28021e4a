#pragma once
// The presence limit (safety.presence_limit, docs/safety-case.md): a spot is one ray, so a person counted
// near the robot may have an arm where no beam goes. While a person has been counted within reach of the
// robot in the last hold seconds, every robot point's speed is kept below the lowest ISO/TS 15066 transient
// contact speed of the body regions that can be at that point's height. What the spots cannot see is
// bounded, not assumed empty. Allocation-free.

#include <limits>

#include "control/detection.hpp"
#include "control/kinematics.hpp"
#include "control/robot_model.hpp"
#include "control/types.hpp"

namespace cellguard::control {

struct PresenceLimitParams {
  // Off built in, so that logs recorded without the key replay as they ran; on in every shipped file.
  bool enabled = false;
  double reach_m = 1.0;  // an arm's reach (0.85 m, docs/references.md) plus a margin
  double hold_s = 2.0;   // a person is assumed still there this long after the last count within reach
  // A count within reach must hold this long (cycles in a row) before the limit engages: a reading's
  // noise near the end of the range can count a person for a cycle or two in an empty cell.
  double confirm_s = 0.02;
  // m_R = M/2 + m_L: the IRB 140's 98 kg manipulator and 6 kg payload (its datasheet). The moving parts
  // weigh less than the whole manipulator, so this bounds m_R from above and the limits from below.
  double robot_mass_kg = 55.0;
  double shortest_m = 1.50;  // statures of the people who work in the cell (docs/references.md)
  double tallest_m = 1.95;
  double floor_z_m = 0.0;  // the floor's height in the robot's base frame
};

// The speed limit at a robot point whose capsule spans [z - half_height, z + half_height] above the floor:
// the lowest transient contact speed of the regions that can be there. Where a head can be, no transient
// contact is admissible: the limit is the face's quasi-static bound (a contact whose peak force stays at
// the quasi-static 65 N), the lowest speed of the table, and is reported as such (docs/safety-case.md).
double presence_speed_limit(const PresenceLimitParams& params, double z_m, double half_height_m) noexcept;

// True when one of the counted points lies within `reach_m` of the robot's surface (its capsules at `data`).
bool person_within_reach(const RobotModel& robot, const KinematicsData& data,
                         const DetectionResult& detection, double reach_m) noexcept;

struct PresenceScale {
  double scale = 1.0;  // in [0, 1]: the factor on the scaled share of the rate
  double lowest_limit_mps = std::numeric_limits<double>::infinity();  // over the robot's points
};

// The largest factor s in [0, 1] on `scaled` such that with the joint rate kept + s * scaled every capsule
// end of the robot (the tool's tip among them), at the configuration in `data`, moves no faster than its
// presence_speed_limit. The controller keeps the evasion's share of the rate and scales the task's: with
// no evasion the whole rate is scaled, its direction kept. A point that the kept share alone takes above
// its limit gives s = 0 (the task gives way entirely; the evasion is not slowed, docs/safety-case.md).
PresenceScale presence_scale(const PresenceLimitParams& params, const RobotModel& robot,
                             const KinematicsData& data, const JointVector& kept,
                             const JointVector& scaled) noexcept;

}  // namespace cellguard::control
