#include "drivers/simcell/person_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "drivers/simcell/ray_cast.hpp"

namespace cellguard::simcell {
namespace {

double first_hit(const PersonCapsules& body, const Ray& ray) {
  double t = kNoHit;
  for (const CapsuleShape& c : body) {
    t = std::min(t, ray_capsule(ray, c));
  }
  return t;
}

TEST(PersonModel, DimensionsFollowTheAnthropometry) {
  const PersonDimensions dims;  // 1.75 m
  PersonPose pose;
  pose.position = Eigen::Vector2d(1.0, 2.0);
  pose.heading = Eigen::Vector2d(0.0, 1.0);  // facing +y: the width lies along x
  PersonCapsules body;
  person_capsules(dims, pose, body);

  const double chest = 0.5 * (dims.hip_height_m() + dims.shoulder_height_m());
  // Depth along the heading, width across it (the arms hang inside the torso's width).
  const double front = first_hit(body, {{1.0, 5.0, chest}, {0, -1, 0}});
  const double back = first_hit(body, {{1.0, -5.0, chest}, {0, 1, 0}});
  EXPECT_NEAR((10.0 - front - back), 0.28, 1e-9);
  const double left = first_hit(body, {{-5.0, 2.0, chest}, {1, 0, 0}});
  const double right = first_hit(body, {{7.0, 2.0, chest}, {-1, 0, 0}});
  EXPECT_NEAR((12.0 - left - right), 0.50, 1e-9);
  // Top of the head at the stature; the feet on the floor.
  EXPECT_NEAR(3.0 - first_hit(body, {{1.0, 2.0, 3.0}, {0, 0, -1}}), 1.75, 1e-9);
  double lowest = 10.0;
  for (const CapsuleShape& c : body) {
    lowest = std::min({lowest, c.a.z() - c.radius, c.b.z() - c.radius});
  }
  EXPECT_NEAR(lowest, 0.0, 1e-9);
  // Arms: radius 0.05; shoulders at the shoulder line.
  EXPECT_DOUBLE_EQ(body[static_cast<std::size_t>(PersonCapsule::kArmLeft)].radius, 0.05);
  EXPECT_NEAR(shoulder_position(dims, pose, Arm::kLeft).z() + dims.arm_radius_m, 0.818 * 1.75, 1e-12);
  EXPECT_LT(shoulder_position(dims, pose, Arm::kLeft).x(), 1.0);  // left of a person facing +y is -x
}

TEST(PersonModel, ArmReachesAbout85cm) {
  const PersonDimensions dims;
  const PersonPose pose;
  const Vector3 shoulder = shoulder_position(dims, pose, Arm::kRight);
  const Vector3 far_target = shoulder + Vector3(3.0, 0.0, 0.0);
  const Vector3 hand = reaching_hand(dims, pose, Arm::kRight, far_target);
  EXPECT_NEAR((hand - shoulder).norm() + dims.arm_radius_m, 0.85, 1e-12);
  EXPECT_NEAR(hand.y(), shoulder.y(), 1e-12);
  const Vector3 near_target = shoulder + Vector3(0.4, 0.0, -0.2);
  EXPECT_TRUE(reaching_hand(dims, pose, Arm::kRight, near_target).isApprox(near_target));
  // A hanging arm points down its full length.
  EXPECT_NEAR(shoulder.z() - resting_hand(dims, pose, Arm::kRight).z(), 0.80, 1e-12);
}

TEST(PersonModel, StatureScalesHeights) {
  PersonDimensions tall;
  tall.stature_m = 1.95;
  PersonDimensions short_person;
  short_person.stature_m = 1.50;
  EXPECT_GT(tall.shoulder_height_m(), short_person.shoulder_height_m() + 0.3);
  EXPECT_GT(tall.hip_height_m(), short_person.hip_height_m());
}

}  // namespace
}  // namespace cellguard::simcell
