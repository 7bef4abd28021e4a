#include "control/safety_controller.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <limits>

#include "control/reference_limiter.hpp"
#include "tests/controller/controller_fixture.hpp"

namespace cellguard::control {
namespace {

using testing::cell_config;
using testing::fixed_task;
using testing::linear_task;
using testing::Loop;
using testing::make_config;
using testing::see;
using testing::tcp_pose_at;
using testing::test_params;
using testing::working_pose;

// Spot indices of the example table: spot 13 looks sideways from link 3, spot 19 from link 4.
constexpr int kLink3Spot = 12;
constexpr int kLink4Spot = 18;

Loop fixed_loop(ControllerParams params = test_params()) {
  return Loop(make_config(fixed_task(tcp_pose_at(working_pose())), params), working_pose());
}

// A linear path of 0.2 m from the working pose, already under way after `run_s`.
Loop moving_loop(double run_s, ControllerParams params = test_params()) {
  const TaskPose a = tcp_pose_at(working_pose());
  TaskPose b = a;
  b.position += Vector3(0.0, 0.2, 0.0);
  Loop loop(make_config(linear_task(a, b), params), working_pose());
  while (loop.time_s < run_s) loop.step();
  return loop;
}

// The link braked on its own and says what it sent (CycleInput::link_reference): the step continues from
// that reference, exactly as from a state that held it, and not from its own.
TEST(SafetyController, TheStepContinuesFromTheLinksReference) {
  Loop loop = moving_loop(1.0);
  CycleInput in = loop.input();
  in.link_reference = true;
  in.link_q_ref = loop.state.q_ref + JointVector::Constant(1e-3);
  in.link_qd_ref = 0.5 * loop.state.qd_ref;
  CycleInput own = in;
  own.link_reference = false;

  ControllerState holding = loop.state;
  holding.q_ref = in.link_q_ref;
  holding.qd_ref = in.link_qd_ref;
  SafetyController from_state;
  CycleOutput expected;
  from_state.step(loop.config, own, holding, expected);
  ControllerState unchanged = loop.state;
  SafetyController from_own;
  CycleOutput own_out;
  from_own.step(loop.config, own, unchanged, own_out);

  const CycleOutput& out = loop.step(in);
  EXPECT_EQ(out.q_ref, expected.q_ref);
  EXPECT_EQ(out.qd_ref, expected.qd_ref);
  EXPECT_EQ(loop.state.q_ref, holding.q_ref);
  EXPECT_NE(out.q_ref, own_out.q_ref);
}

TEST(SafetyController, ALinkReferenceBeforeTheFirstPoseIsIgnored) {
  Loop loop = fixed_loop();
  CycleInput in = loop.input();
  in.link_reference = true;
  in.link_q_ref = working_pose() + JointVector::Constant(0.1);
  const CycleOutput& out = loop.step(in);
  EXPECT_TRUE(loop.state.initialised);
  EXPECT_EQ(out.q_ref, working_pose());  // bumpless at the measured pose
}

TEST(SafetyController, FirstCycleStartsBumplessAtTheMeasuredPose) {
  Loop loop = fixed_loop();
  JointVector q = working_pose();
  q[0] += 0.05;  // the start-up pose differs from the task's
  loop.q = q;
  const CycleOutput& out = loop.step();
  EXPECT_TRUE(loop.state.initialised);
  // Waiting for the sensing (ready_frames good frames), holding the measured pose.
  EXPECT_EQ(out.phase, TaskPhase::kWaiting);
  EXPECT_EQ(out.q_ref, q);
  EXPECT_EQ(out.level, DangerLevel::kWaiting);
  EXPECT_EQ(out.override_reason, OverrideReason::kSensingNotReady);
  for (int k = 1; k < loop.config.params.ready_frames; ++k) loop.step();
  EXPECT_EQ(loop.output.phase, TaskPhase::kApproach);
  EXPECT_LT((loop.output.q_ref - q).norm(), 0.01);
  EXPECT_EQ(loop.output.level, DangerLevel::kLow);
  EXPECT_EQ(loop.output.override_reason, OverrideReason::kNone);
}

TEST(SafetyController, ApproachesTheTaskAndThenRunsIt) {
  Loop loop = fixed_loop();
  JointVector q = working_pose();
  q[0] += 0.2;
  q[2] -= 0.1;
  loop.q = q;
  TaskPhase phase = TaskPhase::kApproach;
  for (int k = 0; k < 2500 && phase != TaskPhase::kRunning; ++k) phase = loop.step().phase;
  EXPECT_EQ(phase, TaskPhase::kRunning);
  for (int k = 0; k < 250; ++k) loop.step();
  EXPECT_LT(loop.output.e_pos.norm(), 1e-3);
  EXPECT_LT(loop.output.e_ori.norm(), 1e-3);
  EXPECT_LT((loop.output.q_ref - working_pose()).norm(), 1e-2);
}

TEST(SafetyController, RunningAdvancesTheTaskClockByThePeriod) {
  Loop loop = moving_loop(0.1);
  ASSERT_EQ(loop.output.phase, TaskPhase::kRunning);
  // The task clock starts slowly (within the task's acceleration limits), then runs at the period.
  double before = loop.output.task_time_s;
  loop.step();
  const double first_advance = loop.output.task_time_s - before;
  EXPECT_GT(first_advance, 0.0);
  EXPECT_LT(first_advance, loop.config.params.period_s);
  for (int k = 0; k < 250; ++k) loop.step();  // 1 s: past the ramp (0.5 s at 0.25 m/s, 0.5 m/s^2)
  before = loop.output.task_time_s;
  loop.step();
  EXPECT_DOUBLE_EQ(loop.output.task_time_s, before + loop.config.params.period_s);
  // The commanded tool follows the path closely.
  for (int k = 0; k < 500; ++k) {
    loop.step();
    EXPECT_LT(loop.output.e_pos.norm(), 2e-3);
  }
}

TEST(SafetyController, MediumDangerKeepsThePositionWhileTheOrientationGives) {
  ControllerParams params = test_params();
  params.delta_th = 1000.0;  // m stays 1
  params.delta_th_f = 2.0;   // f = 0 for any detection at these distances
  Loop loop = fixed_loop(params);
  for (int k = 0; k < 10; ++k) loop.step();
  double worst_position = 0.0;
  for (int k = 0; k < 500; ++k) {
    CycleInput in = loop.input();
    see(in, kLink3Spot, 0.35);
    see(in, kLink4Spot, 0.35);
    const CycleOutput& out = loop.step(in);
    ASSERT_GT(out.detected_points, 0);
    EXPECT_EQ(out.level, DangerLevel::kMedium);
    EXPECT_EQ(out.m, 1.0);
    EXPECT_EQ(out.f, 0.0);
    EXPECT_EQ(out.phase, TaskPhase::kRunning);
    worst_position = std::max(worst_position, out.e_pos.norm());
  }
  EXPECT_LT(worst_position, 5e-3);
  EXPECT_GT(loop.output.e_ori.norm(), 0.02);  // the evasion used the released orientation
  EXPECT_GT(loop.output.qd_evasion.norm(), 0.05);
}

TEST(SafetyController, HighDangerReleasesBothTasksAndRecoveryReturnsToTheSuspendedTask) {
  ControllerParams params = test_params();
  params.delta_th = 2.0;  // m = 0
  params.delta_th_f = 1.5;
  Loop loop = moving_loop(1.0, params);
  const double frozen = loop.output.task_time_s + params.period_s;  // the next cycle's task time
  const Vector3 x_at_suspension = loop.output.x_pos_desired;
  for (int k = 0; k < 250; ++k) {
    CycleInput in = loop.input();
    see(in, kLink3Spot, 0.3);
    see(in, kLink4Spot, 0.3);
    const CycleOutput& out = loop.step(in);
    EXPECT_EQ(out.level, DangerLevel::kHigh);
    EXPECT_EQ(out.phase, TaskPhase::kSuspended);
    EXPECT_DOUBLE_EQ(out.task_time_s, frozen);
  }
  EXPECT_GT(loop.output.e_pos.norm(), 0.01);
  EXPECT_GT(loop.output.e_ori.norm(), 0.01);
  EXPECT_LT((loop.output.x_pos_desired - x_at_suspension).norm(), 0.02);

  // The person leaves: recovery, then the task from where it stopped.
  bool recovered = false;
  bool resumed = false;
  for (int k = 0; k < 2500 && !resumed; ++k) {
    const CycleOutput& out = loop.step();
    if (out.phase == TaskPhase::kRecovering) {
      recovered = true;
      EXPECT_DOUBLE_EQ(out.task_time_s, frozen);
    }
    if (out.phase == TaskPhase::kRunning) {
      resumed = true;
      EXPECT_DOUBLE_EQ(out.task_time_s, frozen);
      EXPECT_LT(out.e_pos.norm(), 1e-3);
      EXPECT_LT(out.e_ori.norm(), 1e-2);
    }
  }
  EXPECT_TRUE(recovered);
  ASSERT_TRUE(resumed);
  // The task restarts where it stopped, its clock ramping up from rest.
  loop.step();
  EXPECT_GT(loop.output.task_time_s, frozen);
  EXPECT_LT(loop.output.task_time_s, frozen + params.period_s);
}

TEST(SafetyController, RecoveryAfterAMediumReleaseReturnsTheOrientationAtABoundedRate) {
  ControllerParams params = test_params();
  params.delta_th = 1000.0;
  params.delta_th_f = 2.0;
  Loop loop = fixed_loop(params);
  for (int k = 0; k < 500; ++k) {
    CycleInput in = loop.input();
    see(in, kLink3Spot, 0.3);
    see(in, kLink4Spot, 0.3);
    loop.step(in);
  }
  const double released = loop.output.e_ori.norm();
  ASSERT_GT(released, 0.05);
  KinematicsData data;
  double worst_rate = 0.0;
  for (int k = 0; k < 1500; ++k) {
    loop.step();
    update_kinematics(loop.config.cell.robot, loop.output.q_ref, loop.output.qd_ref, data);
    worst_rate = std::max(worst_rate, data.angular_velocity[kTcpFrame].norm());
  }
  EXPECT_LT(loop.output.e_ori.norm(), 1e-3);
  EXPECT_LT(loop.output.e_pos.norm(), 1e-3);
  EXPECT_LT(worst_rate, params.recovery.angular_speed * 1.05);
}

struct Cause {
  const char* name;
  OverrideReason reason;
  int spot;
  std::function<void(CycleInput&)> apply;
};

std::vector<Cause> causes() {
  return {
      {"spot fault", OverrideReason::kSpotFault, 7,
       [](CycleInput& in) { in.spots[7].kind = ReadingKind::kFault; }},
      {"NaN distance", OverrideReason::kSpotFault, 3,
       [](CycleInput& in) {
         in.spots[3] = {ReadingKind::kValid, std::numeric_limits<double>::quiet_NaN()};
       }},
      {"sensor stale", OverrideReason::kSensorStale, -1, [](CycleInput& in) { in.sensor_age_s = 0.012; }},
      {"minimum range", OverrideReason::kMinimumRange, 11,
       [](CycleInput& in) {
         in.spots[11] = {ReadingKind::kMinimumRange, 0.0};
       }},
      {"overruns", OverrideReason::kDeadlineOverrun, -1, [](CycleInput& in) { in.consecutive_overruns = 3; }},
      {"NaN joint", OverrideReason::kInvalidInput, -1,
       [](CycleInput& in) { in.q[2] = std::numeric_limits<double>::quiet_NaN(); }},
      {"spot count", OverrideReason::kInvalidInput, -1, [](CycleInput& in) { in.spot_count -= 1; }},
  };
}

TEST(SafetyController, EachOverrideStopsWithinTheLimitsAndResumesAfterTheClearTime) {
  for (const Cause& cause : causes()) {
    SCOPED_TRACE(cause.name);
    ControllerParams params = test_params();
    params.stop_clear_s = 0.2;
    Loop loop = moving_loop(1.5, params);
    ASSERT_EQ(loop.output.phase, TaskPhase::kRunning);
    ASSERT_GT(loop.output.qd_ref.norm(), 0.1);  // moving
    const double frozen = loop.output.task_time_s + params.period_s;
    const ReferenceLimits limits = make_reference_limits(loop.config.cell.robot, params.velocity_scale,
                                                         params.position_margin, params.max_acceleration);
    JointVector previous = loop.output.qd_ref;
    // The cause persists for 0.6 s.
    for (int k = 0; k < 150; ++k) {
      CycleInput in = loop.input();
      cause.apply(in);
      const CycleOutput& out = loop.step(in);
      ASSERT_EQ(out.level, DangerLevel::kStop);
      ASSERT_EQ(out.phase, TaskPhase::kStopped);
      EXPECT_EQ(out.override_reason, cause.reason);
      EXPECT_EQ(out.override_spot, cause.spot);
      EXPECT_FALSE(out.hold);
      for (int j = 0; j < kNumJoints; ++j) {
        EXPECT_LE(std::abs(out.qd_ref[j] - previous[j]),
                  params.max_acceleration[j] * params.period_s * 1.000001);
        EXPECT_GE(out.q_ref[j], limits.lower[j]);
        EXPECT_LE(out.q_ref[j], limits.upper[j]);
      }
      previous = out.qd_ref;
    }
    EXPECT_EQ(loop.output.qd_ref, JointVector::Zero());  // at rest, holding
    const JointVector held = loop.output.q_ref;

    // Cleared: still stopped for stop_clear_s, then recovery and the task from where it stopped.
    const double cleared_at = loop.time_s;
    while (loop.time_s < cleared_at + params.stop_clear_s - 0.5 * params.period_s) {
      const CycleOutput& out = loop.step();
      EXPECT_EQ(out.phase, TaskPhase::kStopped);
      EXPECT_EQ(out.override_reason, cause.reason);
      EXPECT_EQ(out.q_ref, held);
    }
    loop.step();
    EXPECT_EQ(loop.output.phase, TaskPhase::kRecovering);
    EXPECT_EQ(loop.output.override_reason, OverrideReason::kNone);
    EXPECT_DOUBLE_EQ(loop.output.task_time_s, frozen);
  }
}

TEST(SafetyController, OverridesTakePrecedenceOverDanger) {
  ControllerParams params = test_params();
  params.delta_th = 2.0;
  Loop loop = fixed_loop(params);
  for (int k = 0; k <= params.ready_frames; ++k) loop.step();  // past the start-up wait
  CycleInput in = loop.input();
  see(in, kLink3Spot, 0.3);
  in.spots[kLink4Spot] = {ReadingKind::kMinimumRange, 0.0};
  const CycleOutput& out = loop.step(in);
  EXPECT_EQ(out.level, DangerLevel::kStop);
  EXPECT_EQ(out.override_reason, OverrideReason::kMinimumRange);
  EXPECT_EQ(out.override_spot, kLink4Spot);
  EXPECT_GT(out.cdf_n, 0.0);  // the field is still reported
}

TEST(SafetyController, StaleRobotStateHoldsWithoutLatchingAStop) {
  Loop loop = moving_loop(1.0);
  const JointVector q_ref = loop.output.q_ref;
  const double task_time = loop.output.task_time_s;
  CycleInput in = loop.input();
  in.robot_state_fresh = false;
  in.robot_state_age_s = 0.012;
  const CycleOutput& out = loop.step(in);
  EXPECT_TRUE(out.hold);
  EXPECT_EQ(out.override_reason, OverrideReason::kRobotStale);
  EXPECT_EQ(out.level, DangerLevel::kStop);
  EXPECT_EQ(out.q_ref, q_ref);
  EXPECT_EQ(loop.state.q_ref, q_ref);
  EXPECT_EQ(out.phase, TaskPhase::kRunning);
  const CycleOutput& next = loop.step();
  EXPECT_FALSE(next.hold);
  EXPECT_EQ(next.override_reason, OverrideReason::kNone);
  EXPECT_EQ(next.phase, TaskPhase::kRunning);
  EXPECT_DOUBLE_EQ(next.task_time_s, task_time + loop.config.params.period_s);
}

TEST(SafetyController, NoPoseNoStart) {
  Loop loop = fixed_loop();
  loop.q[1] = std::numeric_limits<double>::infinity();
  const CycleOutput& out = loop.step();
  EXPECT_TRUE(out.hold);
  EXPECT_EQ(out.override_reason, OverrideReason::kInvalidInput);
  EXPECT_FALSE(loop.state.initialised);
}

TEST(SafetyController, ReferencesStayWithinTheLimitsDuringALongEvasion) {
  ControllerParams params = test_params();
  params.delta_th = 2.0;
  params.damping /= 4.0;  // a strong push
  params.mass /= 4.0;
  Loop loop = fixed_loop(params);
  const ReferenceLimits limits = make_reference_limits(loop.config.cell.robot, params.velocity_scale,
                                                       params.position_margin, params.max_acceleration);
  JointVector previous = JointVector::Zero();
  for (int k = 0; k < 2500; ++k) {
    CycleInput in = loop.input();
    see(in, 16, 0.25);
    see(in, kLink3Spot, 0.25);
    const CycleOutput& out = loop.step(in);
    for (int j = 0; j < kNumJoints; ++j) {
      ASSERT_GE(out.q_ref[j], limits.lower[j]);
      ASSERT_LE(out.q_ref[j], limits.upper[j]);
      ASSERT_LE(std::abs(out.qd_ref[j]), limits.max_velocity[j] * (1 + 1e-12));
      ASSERT_LE(std::abs(out.qd_ref[j] - previous[j]),
                limits.max_acceleration[j] * params.period_s * 1.000001);
    }
    previous = out.qd_ref;
  }
}

bool bitwise_equal(const CycleOutput& a, const CycleOutput& b) {
  auto same = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof(x)) == 0; };
  bool equal = same(a.q_ref, b.q_ref) && same(a.qd_ref, b.qd_ref) && a.hold == b.hold &&
               same(a.cdf_n, b.cdf_n) && a.cdf_n_spot == b.cdf_n_spot && same(a.m, b.m) && same(a.f, b.f) &&
               a.level == b.level && a.detected_points == b.detected_points && a.fate == b.fate &&
               same(a.sigma, b.sigma) && same(a.qd_evasion, b.qd_evasion) && a.phase == b.phase &&
               same(a.task_time_s, b.task_time_s) && same(a.e_pos, b.e_pos) && same(a.e_ori, b.e_ori) &&
               same(a.x_pos, b.x_pos) && same(a.x_pos_desired, b.x_pos_desired) &&
               a.override_reason == b.override_reason && a.override_spot == b.override_spot &&
               a.limited == b.limited && a.limit_reasons == b.limit_reasons;
  for (int f = 0; f < kNumFrames; ++f) equal = equal && same(a.link_vector[f], b.link_vector[f]);
  return equal;
}

// A scripted run through every phase: danger of all levels, a fault, a stale robot state.
std::vector<CycleOutput> scripted_run() {
  ControllerParams params = test_params();
  params.stop_clear_s = 0.1;
  Loop loop = moving_loop(0.0, params);
  std::vector<CycleOutput> outputs;
  for (int k = 0; k < 1500; ++k) {
    CycleInput in = loop.input();
    const double distance = 0.2 + 0.6 * (0.5 + 0.5 * std::cos(k * 0.01));
    if (k > 100 && k < 900) see(in, kLink3Spot, distance);
    if (k > 300 && k < 600) see(in, kLink4Spot, distance);
    if (k == 950) in.spots[2].kind = ReadingKind::kFault;
    if (k == 1200) in.robot_state_age_s = 0.02;
    outputs.push_back(loop.step(in));
  }
  return outputs;
}

TEST(SafetyController, IsDeterministic) {
  const std::vector<CycleOutput> first = scripted_run();
  const std::vector<CycleOutput> second = scripted_run();
  ASSERT_EQ(first.size(), second.size());
  int levels_seen = 0;
  int limited_seen = 0;
  for (std::size_t k = 0; k < first.size(); ++k) {
    ASSERT_TRUE(bitwise_equal(first[k], second[k])) << "cycle " << k;
    levels_seen |= 1 << static_cast<int>(first[k].level);
    // Without the presence limit the reference limiter's bounds are the only reason for `limited`.
    EXPECT_EQ(first[k].limit_reasons, first[k].limited ? kLimitJoints : kLimitNone) << "cycle " << k;
    limited_seen += first[k].limited ? 1 : 0;
  }
  EXPECT_EQ(levels_seen, 0b11111);  // low, medium, high, stop and the start-up wait all occurred
  EXPECT_GT(limited_seen, 0);
}

}  // namespace
}  // namespace cellguard::control
