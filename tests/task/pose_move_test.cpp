#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "control/task_trajectory.hpp"
#include "tests/task/task_test_util.hpp"

namespace cellguard::control {
namespace {

using testing::angle_between;
using testing::random_limits;
using testing::random_pose;

// Central differences of the sampled pose.
struct Derivatives {
  Vector3 linear_velocity;
  Vector3 angular_velocity;
};

Derivatives numerical_velocity(const PoseMove& move, double t, double h) {
  const TaskReference before = move.sample(t - h);
  const TaskReference after = move.sample(t + h);
  return {(after.pose.position - before.pose.position) / (2.0 * h),
          orientation_error(after.pose.orientation, before.pose.orientation) / (2.0 * h)};
}

TEST(PoseMove, EndpointsAreExactAndAtRest) {
  std::mt19937 rng(21);
  for (int i = 0; i < 100; ++i) {
    const TaskPose from = random_pose(rng);
    const TaskPose to = random_pose(rng);
    const PoseMove move(from, to, random_limits(rng));
    ASSERT_GT(move.duration(), 0.0);
    for (const double t : {-1.0, 0.0}) {
      const TaskReference start = move.sample(t);
      EXPECT_EQ(start.pose.position, from.position);
      EXPECT_LT(angle_between(start.pose.orientation, from.orientation), 1e-15);
      EXPECT_EQ(start.linear_velocity, Vector3::Zero());
      EXPECT_EQ(start.angular_velocity, Vector3::Zero());
    }
    for (const double t : {move.duration(), move.duration() + 5.0}) {
      const TaskReference end = move.sample(t);
      EXPECT_EQ(end.pose.position, to.position);
      EXPECT_LT(angle_between(end.pose.orientation, to.orientation), 1e-15);
      EXPECT_EQ(end.linear_velocity, Vector3::Zero());
      EXPECT_EQ(end.angular_velocity, Vector3::Zero());
    }
    // Just before the end the profile has already converged: no jump at the end.
    const TaskReference almost = move.sample(move.duration() * (1.0 - 1e-9));
    EXPECT_LT((almost.pose.position - to.position).norm(), 1e-9);
    EXPECT_LT(angle_between(almost.pose.orientation, to.orientation), 1e-8);
  }
}

TEST(PoseMove, VelocityIsTheDerivativeOfThePose) {
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const PoseMove move(random_pose(rng), random_pose(rng), random_limits(rng));
    const double h = 1e-6 * move.duration();
    for (int k = 0; k < 50; ++k) {
      const double t = h + unit(rng) * (move.duration() - 2.0 * h);
      const TaskReference ref = move.sample(t);
      const Derivatives numeric = numerical_velocity(move, t, h);
      const double scale = 1.0 + ref.linear_velocity.norm();
      EXPECT_LT((numeric.linear_velocity - ref.linear_velocity).norm(), 1e-5 * scale) << "t " << t;
      EXPECT_LT((numeric.angular_velocity - ref.angular_velocity).norm(), 1e-5 * scale) << "t " << t;
    }
  }
}

TEST(PoseMove, LimitsHoldAndTheDurationIsTight) {
  std::mt19937 rng(23);
  for (int i = 0; i < 100; ++i) {
    const MotionLimits limits = random_limits(rng);
    const PoseMove move(random_pose(rng), random_pose(rng), limits);
    const int steps = 4000;
    const double dt = move.duration() / steps;
    double worst_ratio = 0.0;
    TaskReference previous = move.sample(0.0);
    for (int k = 1; k <= steps; ++k) {
      const TaskReference ref = move.sample(k * dt);
      const double v = ref.linear_velocity.norm() / limits.linear_speed;
      const double w = ref.angular_velocity.norm() / limits.angular_speed;
      const double a = (ref.linear_velocity - previous.linear_velocity).norm() / dt / limits.linear_accel;
      const double alpha =
          (ref.angular_velocity - previous.angular_velocity).norm() / dt / limits.angular_accel;
      EXPECT_LE(v, 1.0 + 1e-9);
      EXPECT_LE(w, 1.0 + 1e-9);
      EXPECT_LE(a, 1.0 + 1e-6);
      EXPECT_LE(alpha, 1.0 + 1e-6);
      worst_ratio = std::max({worst_ratio, v, w, a, alpha});
      previous = ref;
    }
    // Minimal time: some bound is reached (up to the sampling of the acceleration peak).
    EXPECT_GT(worst_ratio, 0.999);
  }
}

TEST(PoseMove, PositionAndOrientationAreSynchronised) {
  std::mt19937 rng(24);
  for (int i = 0; i < 100; ++i) {
    const TaskPose from = random_pose(rng);
    const TaskPose to = random_pose(rng);
    const PoseMove move(from, to, random_limits(rng));
    const double distance = (to.position - from.position).norm();
    const double angle = angle_between(from.orientation, to.orientation);
    for (const double fraction : {0.1, 0.3, 0.5, 0.8}) {
      const TaskReference ref = move.sample(fraction * move.duration());
      // Both parts have covered the same share of their way.
      const double s_linear = (ref.pose.position - from.position).norm() / distance;
      const double s_angular = angle_between(from.orientation, ref.pose.orientation) / angle;
      EXPECT_NEAR(s_linear, s_angular, 1e-9);
      // On the straight line.
      const Vector3 along = (to.position - from.position).normalized();
      const Vector3 offset = ref.pose.position - from.position;
      EXPECT_LT((offset - offset.dot(along) * along).norm(), 1e-12);
    }
  }
}

TEST(PoseMove, AccelerationIsContinuousAtTheEnds) {
  const TaskPose from{Vector3(0.5, 0.0, 0.5), Quaternion::Identity()};
  const TaskPose to{Vector3(0.5, 0.4, 0.5), Quaternion::Identity()};
  const MotionLimits limits;
  const PoseMove move(from, to, limits);
  const double dt = 1e-4 * move.duration();
  // Acceleration near t = 0 and near the end is a small fraction of the bound.
  const double a_start = move.sample(dt).linear_velocity.norm() / dt;
  const double a_end = move.sample(move.duration() - dt).linear_velocity.norm() / dt;
  EXPECT_LT(a_start, 0.01 * limits.linear_accel);
  EXPECT_LT(a_end, 0.01 * limits.linear_accel);
}

TEST(PoseMove, PureTranslationAndPureRotation) {
  const MotionLimits limits;
  const TaskPose origin{Vector3(0.5, 0.0, 0.5), Quaternion::Identity()};
  TaskPose shifted = origin;
  shifted.position.x() += 1.0;
  const PoseMove translation(origin, shifted, limits);
  // Long enough to cruise: T = D/v + ta with ta = 2 v/a.
  EXPECT_NEAR(translation.duration(),
              1.0 / limits.linear_speed + 2.0 * limits.linear_speed / limits.linear_accel, 1e-12);
  EXPECT_EQ(translation.sample(0.5 * translation.duration()).angular_velocity, Vector3::Zero());

  TaskPose turned = origin;
  turned.orientation = Quaternion(Eigen::AngleAxisd(0.1, Vector3::UnitZ()));
  const PoseMove rotation(origin, turned, limits);
  // Too short to cruise: T = 2 sqrt(2 angle / alpha).
  EXPECT_NEAR(rotation.duration(), 2.0 * std::sqrt(2.0 * 0.1 / limits.angular_accel), 1e-12);
  EXPECT_EQ(rotation.sample(0.5 * rotation.duration()).linear_velocity, Vector3::Zero());
  const Vector3 w = rotation.sample(0.5 * rotation.duration()).angular_velocity;
  EXPECT_GT(w.z(), 0.0);
  EXPECT_NEAR(w.normalized().dot(Vector3::UnitZ()), 1.0, 1e-12);
}

TEST(PoseMove, TakesTheShortWayRoundForAntipodalTargets) {
  const TaskPose from{Vector3::Zero(), Quaternion::Identity()};
  TaskPose to = from;
  const Quaternion q(Eigen::AngleAxisd(0.4, Vector3::UnitY()));
  to.orientation = Quaternion(-q.w(), -q.x(), -q.y(), -q.z());
  const PoseMove move(from, to, MotionLimits{});
  double largest = 0.0;
  for (int k = 0; k <= 100; ++k) {
    largest = std::max(
        largest, angle_between(from.orientation, move.sample(k * move.duration() / 100).pose.orientation));
  }
  EXPECT_NEAR(largest, 0.4, 1e-9);
}

TEST(PoseMove, NoMotionHasZeroDuration) {
  const TaskPose pose{Vector3(0.4, 0.1, 0.3), Quaternion(Eigen::AngleAxisd(1.0, Vector3::UnitX()))};
  const PoseMove move(pose, pose, MotionLimits{});
  EXPECT_EQ(move.duration(), 0.0);
  const TaskReference ref = move.sample(0.0);
  EXPECT_EQ(ref.pose.position, pose.position);
  EXPECT_EQ(ref.linear_velocity, Vector3::Zero());
  const PoseMove empty;
  EXPECT_EQ(empty.duration(), 0.0);
  EXPECT_TRUE(empty.sample(1.0).pose.position.allFinite());
}

TEST(PoseMove, NanTimeGivesTheEndAtRest) {
  const TaskPose from{Vector3::Zero(), Quaternion::Identity()};
  const TaskPose to{Vector3(0.3, 0.0, 0.0), Quaternion::Identity()};
  const PoseMove move(from, to, MotionLimits{});
  const TaskReference ref = move.sample(std::nan(""));
  EXPECT_EQ(ref.pose.position, to.position);
  EXPECT_EQ(ref.linear_velocity, Vector3::Zero());
}

}  // namespace
}  // namespace cellguard::control
