#include "control/reference_limiter.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tests/controller/controller_fixture.hpp"

namespace cellguard::control {
namespace {

using testing::cell_config;

constexpr double kPeriod = 0.004;

ReferenceLimits irb140_limits(double velocity_scale = 1.0) {
  return make_reference_limits(cell_config().cell.robot, velocity_scale, 0.01, JointVector::Constant(10.0));
}

void expect_within(const ReferenceLimits& limits, const JointVector& q, const JointVector& qd,
                   const JointVector& qd_prev, const char* what) {
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_GE(q[j], limits.lower[j]) << what << " joint " << j;
    EXPECT_LE(q[j], limits.upper[j]) << what << " joint " << j;
    EXPECT_LE(std::abs(qd[j]), limits.max_velocity[j] * (1.0 + 1e-12)) << what << " joint " << j;
    EXPECT_LE(std::abs(qd[j] - qd_prev[j]), limits.max_acceleration[j] * kPeriod * (1.0 + 1e-9))
        << what << " joint " << j;
  }
}

TEST(ReferenceLimits, FromTheUrdfWithMarginAndScale) {
  const RobotModel& robot = cell_config().cell.robot;
  const ReferenceLimits limits = irb140_limits(0.5);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_DOUBLE_EQ(limits.lower[j], robot.joints[j].lower + 0.01);
    EXPECT_DOUBLE_EQ(limits.upper[j], robot.joints[j].upper - 0.01);
    EXPECT_DOUBLE_EQ(limits.max_velocity[j], 0.5 * robot.joints[j].max_velocity);
  }
}

TEST(ReferenceLimiter, PassesAnAdmissibleStepUnchanged) {
  const ReferenceLimits limits = irb140_limits();
  JointVector q = JointVector::Zero();
  JointVector qd_prev = JointVector::Constant(0.1);
  const JointVector desired = JointVector::Constant(0.12);
  const LimitedReference out = limit_reference(limits, kPeriod, q, qd_prev, desired);
  EXPECT_FALSE(out.limited);
  EXPECT_EQ(out.qd, desired);
  EXPECT_EQ(out.q, q + desired * kPeriod);
}

TEST(ReferenceLimiter, AnAdmissibleChangeOfSignIsNotRoundedIntoALimit) {
  // 0.01055... + (-0.00979... - 0.01055...) is not -0.00979... in binary64: the step is admissible and
  // must come out exactly as asked and not be reported as limited.
  const ReferenceLimits limits = irb140_limits();
  const JointVector q = JointVector::Zero();
  const JointVector qd_prev = JointVector::Constant(0.01055098475906456);
  const JointVector desired = JointVector::Constant(-0.009797238970423132);
  ASSERT_NE(qd_prev[0] + (desired[0] - qd_prev[0]), desired[0]) << "the case no longer rounds";
  const LimitedReference out = limit_reference(limits, kPeriod, q, qd_prev, desired);
  EXPECT_FALSE(out.limited);
  EXPECT_EQ(out.qd, desired);
}

TEST(ReferenceLimiter, ScalesTheWholeStepKeepingItsDirection) {
  const ReferenceLimits limits = irb140_limits(0.5);
  JointVector desired;
  desired << 4.0, -1.0, 0.5, 2.0, 0.0, -3.0;  // joint 1 beyond 0.5 * 3.49 rad/s
  // Already moving along the desired direction: only the velocity bound acts.
  const double speed_fraction = limits.max_velocity[0] / 4.0;
  const JointVector qd_prev = desired * speed_fraction * 0.999;
  const LimitedReference out = limit_reference(limits, kPeriod, JointVector::Zero(), qd_prev, desired);
  EXPECT_TRUE(out.limited);
  EXPECT_NEAR(out.qd[0], limits.max_velocity[0], 1e-12);
  EXPECT_LT((out.qd.normalized() - desired.normalized()).norm(), 1e-12);

  // From rest: the acceleration bound scales the change uniformly.
  const LimitedReference from_rest =
      limit_reference(limits, kPeriod, JointVector::Zero(), JointVector::Zero(), desired);
  EXPECT_TRUE(from_rest.limited);
  EXPECT_NEAR(std::abs(from_rest.qd[0]), 10.0 * kPeriod, 1e-12);
  EXPECT_LT((from_rest.qd.normalized() - desired.normalized()).norm(), 1e-12);
}

TEST(ReferenceLimiter, BrakesToRestBeforeThePositionLimit) {
  const ReferenceLimits limits = irb140_limits();
  JointVector q = JointVector::Zero();
  q[1] = limits.upper[1] - 0.5;
  JointVector qd = JointVector::Zero();
  JointVector desired = JointVector::Zero();
  desired[1] = 3.0;  // straight into the limit
  double closest = 1e9;
  for (int k = 0; k < 2000; ++k) {
    const LimitedReference out = limit_reference(limits, kPeriod, q, qd, desired);
    expect_within(limits, out.q, out.qd, qd, "approach");
    q = out.q;
    qd = out.qd;
    closest = std::min(closest, limits.upper[1] - q[1]);
  }
  EXPECT_LT(closest, 0.01);          // gets there
  EXPECT_LT(std::abs(qd[1]), 1e-9);  // and rests there
  // And may leave again at once.
  desired[1] = -1.0;
  const LimitedReference back = limit_reference(limits, kPeriod, q, qd, desired);
  EXPECT_LT(back.qd[1], 0.0);
}

TEST(ReferenceLimiter, NeverExceedsTheLimitsUnderRandomCommands) {
  const ReferenceLimits limits = irb140_limits(0.8);
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> n(0.0, 1.0);
    JointVector q;
    for (int j = 0; j < kNumJoints; ++j)
      q[j] = limits.lower[j] + unit(rng) * (limits.upper[j] - limits.lower[j]);
    JointVector qd = JointVector::Zero();
    JointVector desired = JointVector::Zero();
    for (int k = 0; k < 20000; ++k) {
      // Piecewise random commands, often far beyond the velocity limits, sometimes extreme.
      if (k % 50 == 0) {
        for (int j = 0; j < kNumJoints; ++j) desired[j] = (k % 1000 == 0 ? 100.0 : 5.0) * n(rng);
      }
      const LimitedReference out = limit_reference(limits, kPeriod, q, qd, desired);
      expect_within(limits, out.q, out.qd, qd, "random");
      if (::testing::Test::HasFailure()) {
        FAIL() << "seed " << seed << " step " << k;
      }
      q = out.q;
      qd = out.qd;
    }
  }
}

TEST(ReferenceLimiter, ANonFiniteCommandBrakes) {
  const ReferenceLimits limits = irb140_limits();
  const JointVector qd_prev = JointVector::Constant(1.0);
  JointVector desired = JointVector::Zero();
  desired[2] = std::numeric_limits<double>::quiet_NaN();
  const LimitedReference out = limit_reference(limits, kPeriod, JointVector::Zero(), qd_prev, desired);
  EXPECT_TRUE(out.limited);
  EXPECT_TRUE(out.qd.allFinite());
  EXPECT_LT(out.qd.norm(), qd_prev.norm());
}

TEST(ReferenceLimiter, AJointOutsideItsRangeMayOnlyMoveBackInside) {
  const ReferenceLimits limits = irb140_limits();
  JointVector q = JointVector::Zero();
  q[0] = limits.upper[0] + 0.005;  // e.g. started there
  const LimitedReference out =
      limit_reference(limits, kPeriod, q, JointVector::Zero(), JointVector::Constant(1.0));
  EXPECT_EQ(out.qd[0], 0.0);
  EXPECT_EQ(out.q[0], q[0]);
  const LimitedReference back =
      limit_reference(limits, kPeriod, q, JointVector::Zero(), JointVector::Constant(-1.0));
  EXPECT_LT(back.qd[0], 0.0);
}

TEST(BrakingRate, StopsAlongThePathWithinTheAccelerationLimits) {
  const ReferenceLimits limits = irb140_limits();
  JointVector qd;
  qd << 2.0, -1.0, 0.5, 3.0, 0.0, -0.2;
  const JointVector direction = qd.normalized();
  int steps = 0;
  while (qd.norm() > 0.0 && steps < 1000) {
    const JointVector next = braking_rate(limits, kPeriod, qd);
    for (int j = 0; j < kNumJoints; ++j) EXPECT_LE(std::abs(next[j] - qd[j]), 10.0 * kPeriod * (1.0 + 1e-12));
    if (next.norm() > 0.0) {
      EXPECT_LT((next.normalized() - direction).norm(), 1e-9);
    }
    qd = next;
    ++steps;
  }
  // 3 rad/s at 10 rad/s^2: 0.3 s, 75 periods.
  EXPECT_GE(steps, 75);
  EXPECT_LE(steps, 76);
}

}  // namespace
}  // namespace cellguard::control
