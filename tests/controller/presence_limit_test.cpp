// The presence limit (safety.presence_limit): robot point speeds near a counted person.
#include "control/presence_limit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "control/contact_limits.hpp"
#include "control/safety_controller.hpp"
#include "tests/controller/controller_fixture.hpp"

namespace cellguard::control {
namespace {

using testing::cell_config;
using testing::linear_task;
using testing::Loop;
using testing::make_config;
using testing::see;
using testing::tcp_pose_at;
using testing::test_params;
using testing::working_pose;

constexpr int kLink3Spot = 12;  // looks sideways from link 3 (see safety_controller_test.cpp)

// Largest speed of any robot capsule end at the state of `data` with joint rate qd.
double fastest_point(const RobotModel& robot, const KinematicsData& data, const JointVector& qd,
                     const PresenceLimitParams& params, double* worst_ratio) {
  double fastest = 0.0;
  *worst_ratio = 0.0;
  for (const Capsule& capsule : robot.capsules) {
    const Transform& frame = data.frame[static_cast<std::size_t>(capsule.frame)];
    for (const Vector3& local : {capsule.a, capsule.b}) {
      const Vector3 p = frame * local;
      const double speed = (point_jacobian(data, capsule.frame, p).topRows<3>() * qd).norm();
      fastest = std::max(fastest, speed);
      *worst_ratio = std::max(*worst_ratio, speed / presence_speed_limit(params, p.z(), capsule.radius));
    }
  }
  return fastest;
}

TEST(PresenceLimit, TheLimitAtAHeightIsTheLowestOfTheRegionsThatCanBeThere) {
  PresenceLimitParams params;
  // At the shins only the lower legs and the arms: the lower legs' 0.19 m/s decides.
  EXPECT_DOUBLE_EQ(presence_speed_limit(params, 0.2, 0.0),
                   transient_speed_limit(BodyRegion::kLowerLegs, params.robot_mass_kg));
  // At 1.0 m the trunk (abdomen, chest of a short person, pelvis, thighs of a tall one): the thighs' 0.35.
  const double at_hips = presence_speed_limit(params, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(at_hips, transient_speed_limit(BodyRegion::kThighsKnees, params.robot_mass_kg));
  // Where a head can be, the face's quasi-static bound, the lowest of all.
  EXPECT_DOUBLE_EQ(presence_speed_limit(params, 1.5, 0.0),
                   quasi_static_speed_limit(BodyRegion::kFace, params.robot_mass_kg));
  // Above everyone's head only the arms: the upper arm's 1.0 m/s.
  EXPECT_DOUBLE_EQ(presence_speed_limit(params, 2.3, 0.0),
                   transient_speed_limit(BodyRegion::kUpperArmElbow, params.robot_mass_kg));
  // A floor lower in the base frame moves every band down with it.
  params.floor_z_m = -1.0;
  EXPECT_DOUBLE_EQ(presence_speed_limit(params, 0.0, 0.0), at_hips);
}

TEST(PresenceLimit, TheScaleKeepsEveryPointBelowItsLimitAndTheDirection) {
  const RobotModel& robot = cell_config().cell.robot;
  PresenceLimitParams params;
  KinematicsData data;
  update_kinematics(robot, working_pose(), JointVector::Zero(), data);
  JointVector qd;
  qd << 1.0, -0.6, 0.8, 1.5, -1.0, 2.0;  // fast: several points far above their limits
  double ratio = 0.0;
  fastest_point(robot, data, qd, params, &ratio);
  ASSERT_GT(ratio, 2.0);
  const PresenceScale scaled = presence_scale(params, robot, data, JointVector::Zero(), qd);
  EXPECT_NEAR(scaled.scale, 1.0 / ratio, 1e-12);  // the point with the worst ratio lands on its limit
  double after = 0.0;
  fastest_point(robot, data, scaled.scale * qd, params, &after);
  EXPECT_NEAR(after, 1.0, 1e-9);
  // A slow rate is left alone.
  EXPECT_DOUBLE_EQ(presence_scale(params, robot, data, JointVector::Zero(), qd * (0.5 / ratio)).scale, 1.0);
}

TEST(PresenceLimit, TheEvasionShareIsKeptAndTheTaskShareGivesWay) {
  const RobotModel& robot = cell_config().cell.robot;
  PresenceLimitParams params;
  KinematicsData data;
  update_kinematics(robot, working_pose(), JointVector::Zero(), data);
  JointVector task;
  task << 1.0, -0.6, 0.8, 1.5, -1.0, 2.0;
  JointVector evasion;
  evasion << -0.05, 0.05, 0.0, 0.0, 0.0, 0.0;
  double evasion_ratio = 0.0;
  fastest_point(robot, data, evasion, params, &evasion_ratio);
  ASSERT_LT(evasion_ratio, 1.0);
  const PresenceScale scaled = presence_scale(params, robot, data, evasion, task);
  ASSERT_GT(scaled.scale, 0.0);
  ASSERT_LT(scaled.scale, 1.0);
  double ratio = 0.0;
  fastest_point(robot, data, evasion + scaled.scale * task, params, &ratio);
  EXPECT_NEAR(ratio, 1.0, 1e-9);  // the tightest point lands on its limit
  // An evasion that alone exceeds a limit is not slowed: the task gives way entirely.
  EXPECT_EQ(presence_scale(params, robot, data, evasion * (2.0 / evasion_ratio), task).scale, 0.0);
}

TEST(PresenceLimit, APersonCountedBesideTheArmIsWithinReach) {
  const RobotModel& robot = cell_config().cell.robot;
  KinematicsData data;
  update_kinematics(robot, working_pose(), JointVector::Zero(), data);
  DetectionResult detection;
  EXPECT_FALSE(person_within_reach(robot, data, detection, 1.0));  // nobody counted
  detection.count = 1;
  detection.point[0].position = data.frame[kTcpFrame].translation() + Vector3(0.0, 0.0, 0.6);
  EXPECT_TRUE(person_within_reach(robot, data, detection, 1.0));
  EXPECT_FALSE(person_within_reach(robot, data, detection, 0.3));
}

// A fast linear path, as in the controller's tests, with the limit on.
Loop fast_loop(bool presence) {
  ControllerParams params = test_params();
  params.presence.enabled = presence;
  params.presence.hold_s = 0.5;
  params.delta_th = 1e6;  // no release: the task keeps moving while a person is counted
  params.delta_th_f = 1e6;
  // Evasion too heavy to move: the rate is the task's alone, which the limit scales as a whole.
  params.mass.setConstant(1e9);
  params.damping.setConstant(1e9);
  const TaskPose a = tcp_pose_at(working_pose());
  TaskPose b = a;
  b.position += Vector3(0.0, 0.4, 0.0);
  MotionLimits limits;
  limits.linear_speed = 1.0;
  limits.linear_accel = 2.0;
  Loop loop(make_config(linear_task(a, b, limits), params), working_pose());
  while (loop.time_s < 2.0) loop.step();
  return loop;
}

double worst_ratio_of(const Loop& loop) {
  KinematicsData data;
  update_kinematics(loop.config.cell.robot, loop.q, JointVector::Zero(), data);
  double ratio = 0.0;
  fastest_point(loop.config.cell.robot, data, loop.output.qd_ref, loop.config.params.presence, &ratio);
  return ratio;
}

TEST(PresenceLimit, EngagesWithAPersonCountedReleasesAfterTheHoldAndKeepsTheDirection) {
  Loop loop = fast_loop(true);
  ASSERT_FALSE(loop.output.presence_engaged);
  EXPECT_EQ(loop.output.limit_reasons & kLimitPresence, 0);

  // A person counted beside link 3: engaged; within a few cycles (the acceleration bound) every point is
  // below its limit, and the rate keeps the direction the unlimited controller asks for.
  double worst = 0.0;
  int compared = 0;
  for (int k = 0; k < 250; ++k) {
    CycleInput in = loop.input();
    see(in, kLink3Spot, 0.7);
    ControllerState unlimited_state = loop.state;
    unlimited_state.presence_seen = false;
    ControllerConfig unlimited_config = loop.config;
    unlimited_config.params.presence.enabled = false;
    // No joint bound either: its rate is the controller's own, which the limit may only scale.
    unlimited_config.params.max_acceleration.setConstant(1e9);
    unlimited_config.params.velocity_scale = 1e3;
    SafetyController unlimited;
    CycleOutput unlimited_out;
    unlimited.step(unlimited_config, in, unlimited_state, unlimited_out);

    const CycleOutput& out = loop.step(in);
    // Engaged once the count has held confirm_s (5 cycles at 250 Hz).
    ASSERT_EQ(out.presence_engaged, k >= 4) << k;
    if (k >= 50) {
      worst = std::max(worst, worst_ratio_of(loop));
      if (out.limit_reasons == kLimitPresence && unlimited_out.limit_reasons == kLimitNone &&
          unlimited_out.qd_ref.norm() > 1e-6) {
        ++compared;
        // Same state in, the only difference the factor: parallel rates.
        const double cosine =
            out.qd_ref.dot(unlimited_out.qd_ref) / (out.qd_ref.norm() * unlimited_out.qd_ref.norm());
        EXPECT_GT(cosine, 1.0 - 1e-9) << k;
      }
    }
  }
  EXPECT_GT(compared, 50);
  EXPECT_LE(worst, 1.0 + 1e-6);
  EXPECT_GT(worst, 0.5);  // it did limit: the path asks for more than the limit

  // The person leaves: the limit holds for hold_s, then releases.
  const double left_at = loop.time_s;
  bool released = false;
  for (int k = 0; k < 250 && !released; ++k) {
    const CycleOutput& out = loop.step();
    if (!out.presence_engaged) {
      released = true;
      EXPECT_GE(loop.time_s - left_at, loop.config.params.presence.hold_s);
      EXPECT_LT(loop.time_s - left_at, loop.config.params.presence.hold_s + 0.02);
    }
  }
  EXPECT_TRUE(released);
  double free_worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    loop.step();
    free_worst = std::max(free_worst, worst_ratio_of(loop));
  }
  EXPECT_GT(free_worst, 1.0);  // free again: the path's own speed exceeds the presence limits
}

TEST(PresenceLimit, NeverEngagesWithNobodyCounted) {
  Loop loop = fast_loop(true);
  for (int k = 0; k < 2500; ++k) {
    const CycleOutput& out = loop.step();
    ASSERT_FALSE(out.presence_engaged) << k;
    ASSERT_EQ(out.limit_reasons & kLimitPresence, 0) << k;
  }
}

TEST(PresenceLimit, OffItLeavesTheRateAlone) {
  Loop loop = fast_loop(false);
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    CycleInput in = loop.input();
    see(in, kLink3Spot, 0.7);
    const CycleOutput& out = loop.step(in);
    ASSERT_FALSE(out.presence_engaged);
    ASSERT_EQ(out.limit_reasons & kLimitPresence, 0);
    worst = std::max(worst, worst_ratio_of(loop));
  }
  EXPECT_GT(worst, 1.0);
}

}  // namespace
}  // namespace cellguard::control
