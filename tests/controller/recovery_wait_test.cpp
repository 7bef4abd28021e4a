// controller.recovery_wait: a recovery that its own motion would interrupt waits instead of lunging.
#include <gtest/gtest.h>

#include <cmath>

#include "control/safety_controller.hpp"
#include "tests/controller/controller_fixture.hpp"

namespace cellguard::control {
namespace {

using testing::linear_task;
using testing::Loop;
using testing::make_config;
using testing::see;
using testing::tcp_pose_at;
using testing::test_params;
using testing::working_pose;

constexpr int kLink3Spot = 12;
constexpr int kLink4Spot = 18;

struct Outcome {
  int lunges = 0;  // recoveries interrupted by level high within 1 s of their start
  int recoveries = 0;
  bool waited = false;     // m = 1 while still suspended
  double task_time = 0.0;  // where the task's clock got to
};

// What every spot reads of a ball (a person's shoulder, say) fixed in the cell: the beam's distance to its
// surface, or nothing in range.
CycleInput sense_ball(const Loop& loop, const Vector3& centre, double radius) {
  CycleInput in = loop.input();
  KinematicsData data;
  update_kinematics(loop.config.cell.robot, loop.q, loop.qd, data);
  const auto& spots = loop.config.cell.spots.spots;
  for (std::size_t i = 0; i < spots.size(); ++i) {
    const Vector3 o = spot_origin(data, spots[i]);
    const Vector3 u = spot_direction(data, spots[i]);
    const Vector3 oc = centre - o;
    const double along = oc.dot(u);
    const double miss2 = oc.squaredNorm() - along * along;
    if (along <= 0.0 || miss2 > radius * radius) continue;
    const double d = along - std::sqrt(radius * radius - miss2);
    if (d > 0.1 && d < 0.8) see(in, static_cast<int>(i), d);
  }
  return in;
}

// A person steps up beside link 3 (0.30 m along spot 13's beam) until the task is released, then steps
// back to `after` along the same beam and stays there.
Outcome run(bool wait, double after) {
  ControllerParams params = test_params();
  params.recovery_wait = wait;
  const TaskPose a = tcp_pose_at(working_pose());
  TaskPose b = a;
  b.position += Vector3(0.0, 0.2, 0.0);
  Loop loop(make_config(linear_task(a, b), params), working_pose());
  while (loop.time_s < 1.0) loop.step();
  KinematicsData start;
  update_kinematics(loop.config.cell.robot, loop.q, loop.qd, start);
  const Spot& spot = loop.config.cell.spots.spots[kLink3Spot];
  const Vector3 o = spot_origin(start, spot);
  const Vector3 u = spot_direction(start, spot);
  constexpr double kRadius = 0.15;
  Outcome outcome;
  double recovery_start = -1.0;
  for (int k = 0; k < 5000; ++k) {
    const double d = k < 250 ? 0.30 : after;
    const CycleInput in = sense_ball(loop, o + u * (d + kRadius), kRadius);
    const TaskPhase before = loop.state.phase;
    const CycleOutput& out = loop.step(in);
    if (out.phase == TaskPhase::kRecovering && before != TaskPhase::kRecovering) {
      recovery_start = loop.time_s;
      ++outcome.recoveries;
    }
    if (recovery_start >= 0.0 && out.level == DangerLevel::kHigh) {
      if (loop.time_s - recovery_start <= 1.0) ++outcome.lunges;
      recovery_start = -1.0;
    }
    if (out.phase == TaskPhase::kSuspended && out.m == 1.0) outcome.waited = true;
  }
  outcome.task_time = loop.state.task_time_s;
  return outcome;
}

TEST(RecoveryWait, APersonStillBesideTheWayBackIsNotLungedAt) {
  // 0.30 m from link 3: without the wait every recovery runs into the field again.
  const Outcome off = run(false, 0.30);
  const Outcome on = run(true, 0.30);
  ASSERT_GE(off.lunges, 10);  // the situation does provoke lunges
  EXPECT_TRUE(on.waited);
  EXPECT_LE(on.lunges * 4, off.lunges);
}

TEST(RecoveryWait, APersonWhoStepsBackReleasesTheWaitAndTheTaskGoesOnAsWithout) {
  const Outcome off = run(false, 0.60);
  const Outcome on = run(true, 0.60);
  EXPECT_FALSE(on.waited);
  EXPECT_EQ(on.recoveries, off.recoveries);
  EXPECT_DOUBLE_EQ(on.task_time, off.task_time);  // nothing for the wait to hold: the same run
  EXPECT_GT(on.task_time, 10.0);
}

}  // namespace
}  // namespace cellguard::control
