#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "control/task_trajectory.hpp"
#include "tests/task/task_test_util.hpp"

namespace cellguard::control {
namespace {

using testing::random_orientation;
using testing::random_unit_vector;

constexpr double kPi = std::numbers::pi;

Quaternion rotated(double angle, const Vector3& axis, const Quaternion& q) {
  return Quaternion(Eigen::AngleAxisd(angle, axis)) * q;
}

TEST(OrientationError, ZeroForEqualOrientations) {
  std::mt19937 rng(11);
  for (int i = 0; i < 200; ++i) {
    const Quaternion q = random_orientation(rng);
    EXPECT_LT(orientation_error(q, q).norm(), 1e-12);
    EXPECT_EQ(orientation_error(Quaternion::Identity(), Quaternion::Identity()), Vector3::Zero());
  }
}

TEST(OrientationError, IsTheRotationVectorTakingActualToDesired) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> angle_of(0.0, kPi - 1e-3);
  for (int i = 0; i < 500; ++i) {
    const Quaternion actual = random_orientation(rng);
    const Vector3 axis = random_unit_vector(rng);
    const double angle = angle_of(rng);
    const Quaternion desired = rotated(angle, axis, actual);
    const Vector3 e = orientation_error(desired, actual);
    EXPECT_NEAR(e.norm(), angle, 1e-9);
    EXPECT_LT((e - angle * axis).norm(), 1e-9);
    // Rotating `actual` by e (in the base frame) gives `desired`.
    const Quaternion recovered = rotated(e.norm(), e.normalized(), actual);
    EXPECT_LT(testing::angle_between(recovered, desired), 1e-9);
  }
}

TEST(OrientationError, MagnitudeNeverExceedsPi) {
  std::mt19937 rng(13);
  for (int i = 0; i < 500; ++i) {
    const Vector3 e = orientation_error(random_orientation(rng), random_orientation(rng));
    EXPECT_LE(e.norm(), kPi + 1e-12);
  }
}

TEST(OrientationError, AntipodalQuaternionsAreTheSameOrientation) {
  std::mt19937 rng(14);
  for (int i = 0; i < 200; ++i) {
    const Quaternion a = random_orientation(rng);
    const Quaternion d = random_orientation(rng);
    const Quaternion minus_a(-a.w(), -a.x(), -a.y(), -a.z());
    const Quaternion minus_d(-d.w(), -d.x(), -d.y(), -d.z());
    const Vector3 e = orientation_error(d, a);
    EXPECT_LT((orientation_error(minus_d, a) - e).norm(), 1e-12);
    EXPECT_LT((orientation_error(d, minus_a) - e).norm(), 1e-12);
    EXPECT_LT((orientation_error(minus_d, minus_a) - e).norm(), 1e-12);
    EXPECT_LT(orientation_error(minus_a, a).norm(), 1e-12);
  }
}

TEST(OrientationError, RobustNearPi) {
  std::mt19937 rng(15);
  for (const double gap : {1e-3, 1e-6, 1e-9, 1e-12, 0.0}) {
    for (int i = 0; i < 50; ++i) {
      const Quaternion actual = random_orientation(rng);
      const Vector3 axis = random_unit_vector(rng);
      const double angle = kPi - gap;
      const Vector3 e = orientation_error(rotated(angle, axis, actual), actual);
      ASSERT_TRUE(e.allFinite());
      EXPECT_NEAR(e.norm(), angle, 1e-7) << "gap " << gap;
      // At pi exactly both senses of the axis are the same rotation.
      EXPECT_NEAR(std::abs(e.normalized().dot(axis)), 1.0, 1e-7) << "gap " << gap;
    }
  }
}

TEST(OrientationError, RobustNearZero) {
  std::mt19937 rng(16);
  for (const double angle : {1e-4, 1e-8, 1e-10, 1e-13}) {
    const Quaternion actual = random_orientation(rng);
    const Vector3 axis = random_unit_vector(rng);
    const Vector3 e = orientation_error(rotated(angle, axis, actual), actual);
    ASSERT_TRUE(e.allFinite());
    EXPECT_LT((e - angle * axis).norm(), 1e-12 + angle * 1e-6) << "angle " << angle;
  }
}

TEST(OrientationError, AcceptsUnnormalisedInput) {
  std::mt19937 rng(17);
  const Quaternion actual = random_orientation(rng);
  const Quaternion desired = rotated(0.7, Vector3::UnitX(), actual);
  Quaternion scaled = desired;
  scaled.coeffs() *= 3.0;
  EXPECT_LT((orientation_error(scaled, actual) - orientation_error(desired, actual)).norm(), 1e-12);
}

TEST(OrientationError, DegenerateInputGivesZeroNotNan) {
  Quaternion zero(0.0, 0.0, 0.0, 0.0);
  EXPECT_TRUE(orientation_error(zero, Quaternion::Identity()).allFinite());
}

}  // namespace
}  // namespace cellguard::control
