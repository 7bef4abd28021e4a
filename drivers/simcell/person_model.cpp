#include "drivers/simcell/person_model.hpp"

#include <algorithm>

namespace cellguard::simcell {
namespace {

double side(Arm arm) { return arm == Arm::kLeft ? 1.0 : -1.0; }

Vector3 on_floor(const PersonPose& pose, double forward, double left, double up) {
  const Eigen::Vector2d lateral(-pose.heading.y(), pose.heading.x());
  const Eigen::Vector2d xy = pose.position + forward * pose.heading + left * lateral;
  return Vector3(xy.x(), xy.y(), up);
}

}  // namespace

Transform person_frame(const PersonPose& pose) {
  Transform frame = Transform::Identity();
  control::Matrix3 rotation;
  rotation << pose.heading.x(), -pose.heading.y(), 0.0,  //
      pose.heading.y(), pose.heading.x(), 0.0,           //
      0.0, 0.0, 1.0;
  frame.linear() = rotation;
  frame.translation() = Vector3(pose.position.x(), pose.position.y(), 0.0);
  return frame;
}

Vector3 shoulder_position(const PersonDimensions& dims, const PersonPose& pose, Arm arm) {
  // The arms sit inside the torso's width, the shoulder joint one arm radius below the shoulder line.
  const double lateral = side(arm) * (0.5 * dims.torso_width_m - dims.arm_radius_m);
  return on_floor(pose, 0.0, lateral, dims.shoulder_height_m() - dims.arm_radius_m);
}

Vector3 resting_hand(const PersonDimensions& dims, const PersonPose& pose, Arm arm) {
  return shoulder_position(dims, pose, arm) - Vector3(0.0, 0.0, dims.arm_reach_m - dims.arm_radius_m);
}

Vector3 reaching_hand(const PersonDimensions& dims, const PersonPose& pose, Arm arm, const Vector3& target) {
  const Vector3 shoulder = shoulder_position(dims, pose, arm);
  const Vector3 to_target = target - shoulder;
  const double distance = to_target.norm();
  const double segment = dims.arm_reach_m - dims.arm_radius_m;
  if (distance <= segment) {
    return target;
  }
  return shoulder + to_target * (segment / distance);
}

void person_capsules(const PersonDimensions& dims, const PersonPose& pose, PersonCapsules& out) {
  const double shoulder_z = dims.shoulder_height_m();
  const double hip_z = dims.hip_height_m();
  const double torso_r = 0.5 * dims.torso_depth_m;
  const double torso_offset = std::max(0.0, 0.5 * dims.torso_width_m - torso_r);

  const Vector3 head = on_floor(pose, 0.0, 0.0, dims.stature_m - dims.head_radius_m);
  out[static_cast<std::size_t>(PersonCapsule::kHead)] = {head, head, dims.head_radius_m};

  // Torso: top of the capsules at the shoulder line, bottom at the hips; the centre one keeps the full
  // depth across the middle.
  for (const double s : {0.0, 1.0, -1.0}) {
    const auto index = s > 0.0   ? PersonCapsule::kTorsoLeft
                       : s < 0.0 ? PersonCapsule::kTorsoRight
                                 : PersonCapsule::kTorsoCentre;
    out[static_cast<std::size_t>(index)] = {on_floor(pose, 0.0, s * torso_offset, hip_z),
                                            on_floor(pose, 0.0, s * torso_offset, shoulder_z - torso_r),
                                            torso_r};
  }
  // Legs: from the hips down to the floor.
  const double leg_offset = 0.5 * torso_offset + 0.5 * dims.leg_radius_m;
  for (const double s : {1.0, -1.0}) {
    const auto index = s > 0.0 ? PersonCapsule::kLegLeft : PersonCapsule::kLegRight;
    out[static_cast<std::size_t>(index)] = {on_floor(pose, 0.0, s * leg_offset, dims.leg_radius_m),
                                            on_floor(pose, 0.0, s * leg_offset, hip_z), dims.leg_radius_m};
  }
  for (const Arm arm : {Arm::kLeft, Arm::kRight}) {
    const auto a = static_cast<std::size_t>(arm);
    const Vector3 shoulder = shoulder_position(dims, pose, arm);
    const Vector3 hand = pose.hand_set[a] ? pose.hand[a] : resting_hand(dims, pose, arm);
    const auto index = arm == Arm::kLeft ? PersonCapsule::kArmLeft : PersonCapsule::kArmRight;
    out[static_cast<std::size_t>(index)] = {shoulder, hand, dims.arm_radius_m};
  }
}

}  // namespace cellguard::simcell
