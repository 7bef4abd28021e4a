#include "drivers/simcell/person_track.hpp"

#include <cmath>

namespace cellguard::simcell {

double reach_extension(const ReachSpec& reach, double t) noexcept {
  if (t <= reach.start_s || t >= reach.end_s + reach.ramp_s) {
    return 0.0;
  }
  if (t < reach.start_s + reach.ramp_s) {
    return (t - reach.start_s) / reach.ramp_s;
  }
  if (t <= reach.end_s) {
    return 1.0;
  }
  return 1.0 - (t - reach.end_s) / reach.ramp_s;
}

PersonTrack::PersonTrack(const PersonSpec& spec)
    : dims_(spec.dims),
      path_(spec.path),
      facing_(spec.facing),
      fixed_heading_(std::cos(spec.yaw_rad), std::sin(spec.yaw_rad)),
      has_board_(spec.board.has_value()),
      board_(spec.board.value_or(BoardSpec{})),
      reaches_(spec.reaches) {}

Eigen::Vector2d PersonTrack::heading(double t, const Eigen::Vector2d& position) const noexcept {
  constexpr double kTiny = 1e-9;
  switch (facing_) {
    case Facing::kFixed:
      return fixed_heading_;
    case Facing::kRobot:
      if (position.norm() > kTiny) {
        return -position.normalized();
      }
      break;
    case Facing::kPath:
      break;
  }
  const Eigen::Vector2d walking = path_.walking_direction(t);
  return walking.isZero() ? Eigen::Vector2d::UnitX() : walking;
}

Vector3 PersonTrack::rest_hand(const PersonPose& pose, Arm arm) const noexcept {
  if (!has_board_) {
    return resting_hand(dims_, pose, arm);
  }
  // Holding the board by its side edges, just behind its near face.
  const double side = arm == Arm::kLeft ? 1.0 : -1.0;
  const Vector3 grasp(board_.centre.x() - 0.5 * board_.size.x() - dims_.arm_radius_m,
                      board_.centre.y() + side * (0.5 * board_.size.y() - dims_.arm_radius_m),
                      board_.centre.z());
  return reaching_hand(dims_, pose, arm, person_frame(pose) * grasp);
}

PersonPose PersonTrack::pose(double t) const noexcept {
  PersonPose pose;
  pose.position = path_.position(t);
  pose.heading = heading(t, pose.position);
  for (const Arm arm : {Arm::kLeft, Arm::kRight}) {
    const auto a = static_cast<std::size_t>(arm);
    const Vector3 rest = rest_hand(pose, arm);
    Vector3 hand = rest;
    for (const ReachSpec& reach : reaches_) {  // a later reach of the same arm takes over
      const double extension = reach.arm == arm ? reach_extension(reach, t) : 0.0;
      if (extension > 0.0) {
        hand = rest + extension * (reaching_hand(dims_, pose, arm, reach.target) - rest);
      }
    }
    pose.hand[a] = hand;
    pose.hand_set[a] = true;
  }
  return pose;
}

void PersonTrack::capsules(const PersonPose& pose, PersonCapsules& out) const noexcept {
  person_capsules(dims_, pose, out);
}

BoxShape PersonTrack::board(const PersonPose& pose) const noexcept {
  BoxShape box;
  box.pose = person_frame(pose) * Eigen::Translation3d(board_.centre);
  box.half_extents = 0.5 * board_.size;
  return box;
}

}  // namespace cellguard::simcell
