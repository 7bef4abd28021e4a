#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "control/task_trajectory.hpp"
#include "tests/task/task_test_util.hpp"

namespace cellguard::control {
namespace {

using testing::angle_between;
using testing::random_limits;
using testing::random_pose;

TaskSpec random_spec(std::mt19937& rng, int count, bool cyclic) {
  std::uniform_real_distribution<double> dwell(0.0, 1.0);
  TaskSpec spec;
  spec.kind = count == 1 ? TaskKind::kFixedPose : TaskKind::kWaypoints;
  spec.count = count;
  spec.cyclic = cyclic;
  spec.limits = random_limits(rng);
  for (int i = 0; i < count; ++i) {
    spec.waypoints[static_cast<std::size_t>(i)] = {random_pose(rng), i % 2 == 0 ? dwell(rng) : 0.0};
  }
  return spec;
}

const TaskPose& pose_of(const TaskSpec& spec, int i) {
  return spec.waypoints[static_cast<std::size_t>(i)].pose;
}

void expect_at_rest_at(const TaskReference& ref, const TaskPose& pose) {
  EXPECT_EQ(ref.pose.position, pose.position);
  EXPECT_LT(angle_between(ref.pose.orientation, pose.orientation), 1e-12);
  EXPECT_EQ(ref.linear_velocity, Vector3::Zero());
  EXPECT_EQ(ref.angular_velocity, Vector3::Zero());
}

std::string invalid_argument_message(const TaskSpec& spec) {
  try {
    const TaskTrajectory trajectory(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TaskTrajectory, FixedPoseNeverMoves) {
  std::mt19937 rng(31);
  const TaskSpec spec = random_spec(rng, 1, true);
  const TaskTrajectory trajectory(spec);
  EXPECT_EQ(trajectory.cycle_duration(), 0.0);
  for (const double t : {-1.0, 0.0, 0.5, 100.0, 1e9}) {
    expect_at_rest_at(trajectory.sample(t), pose_of(spec, 0));
  }
}

TEST(TaskTrajectory, LinearPathGoesBackAndForth) {
  TaskSpec spec;
  spec.kind = TaskKind::kLinearPath;
  spec.count = 2;
  spec.waypoints[0] = {{Vector3(0.5, -0.3, 0.5), Quaternion::Identity()}, 0.5};
  spec.waypoints[1] = {{Vector3(0.5, 0.3, 0.5), Quaternion::Identity()}, 0.25};
  const TaskTrajectory trajectory(spec);
  const PoseMove leg(spec.waypoints[0].pose, spec.waypoints[1].pose, spec.limits);
  EXPECT_NEAR(trajectory.cycle_duration(), 0.5 + 0.25 + 2.0 * leg.duration(), 1e-12);
  const double arrive = 0.5 + leg.duration();
  expect_at_rest_at(trajectory.sample(0.25), pose_of(spec, 0));
  expect_at_rest_at(trajectory.sample(arrive + 0.1), pose_of(spec, 1));
  // Halfway out it moves towards +y, halfway back towards -y, at the same speed.
  const TaskReference out = trajectory.sample(0.5 + 0.5 * leg.duration());
  const TaskReference back = trajectory.sample(arrive + 0.25 + 0.5 * leg.duration());
  EXPECT_GT(out.linear_velocity.y(), 0.0);
  EXPECT_LT(back.linear_velocity.y(), 0.0);
  EXPECT_NEAR(out.linear_velocity.norm(), back.linear_velocity.norm(), 1e-12);
  EXPECT_NEAR(out.pose.position.y(), 0.0, 1e-12);
  // The second pass repeats the first.
  expect_at_rest_at(trajectory.sample(trajectory.cycle_duration() + 0.25), pose_of(spec, 0));
}

TEST(TaskTrajectory, NonCyclicStaysAtTheLastWaypoint) {
  std::mt19937 rng(32);
  const TaskSpec spec = random_spec(rng, 4, false);
  const TaskTrajectory trajectory(spec);
  EXPECT_GT(trajectory.cycle_duration(), 0.0);
  for (const double extra : {0.0, 1.0, 1e6}) {
    expect_at_rest_at(trajectory.sample(trajectory.cycle_duration() + extra), pose_of(spec, 3));
  }
}

TEST(TaskTrajectory, DwellsStandStillAtTheWaypoint) {
  std::mt19937 rng(33);
  TaskSpec spec = random_spec(rng, 3, true);
  spec.waypoints[0].dwell_s = 0.7;
  spec.waypoints[1].dwell_s = 0.3;
  const TaskTrajectory trajectory(spec);
  const PoseMove first(pose_of(spec, 0), pose_of(spec, 1), spec.limits);
  expect_at_rest_at(trajectory.sample(0.0), pose_of(spec, 0));
  expect_at_rest_at(trajectory.sample(0.69), pose_of(spec, 0));
  expect_at_rest_at(trajectory.sample(0.7 + first.duration() + 0.01), pose_of(spec, 1));
  expect_at_rest_at(trajectory.sample(0.7 + first.duration() + 0.29), pose_of(spec, 1));
  EXPECT_GT(trajectory.sample(0.7 + 0.5 * first.duration()).linear_velocity.norm(), 0.0);
}

TEST(TaskTrajectory, IsContinuousThroughTheWrapAround) {
  std::mt19937 rng(34);
  for (int n = 2; n <= 6; ++n) {
    TaskSpec spec = random_spec(rng, n, true);
    spec.waypoints[0].dwell_s = 0.0;  // the wrap falls in the middle of nothing but motion boundaries
    const TaskTrajectory trajectory(spec);
    const double period = trajectory.cycle_duration();
    const double dt = 1e-3;
    const double max_step_linear = spec.limits.linear_speed * dt * (1.0 + 1e-6);
    const double max_step_angular = spec.limits.angular_speed * dt * (1.0 + 1e-6);
    TaskReference previous = trajectory.sample(0.0);
    // Two and a half passes, each cycle boundary included.
    const int steps = static_cast<int>(2.5 * period / dt);
    for (int k = 1; k <= steps; ++k) {
      const TaskReference ref = trajectory.sample(k * dt);
      ASSERT_LE((ref.pose.position - previous.pose.position).norm(), max_step_linear) << "t " << k * dt;
      ASSERT_LE(angle_between(ref.pose.orientation, previous.pose.orientation), max_step_angular)
          << "t " << k * dt;
      previous = ref;
    }
    // Either side of the boundary: both near the first waypoint, nearly at rest.
    for (const double t : {period - 1e-7, period + 1e-7, 2.0 * period - 1e-7}) {
      const TaskReference ref = trajectory.sample(t);
      EXPECT_LT((ref.pose.position - pose_of(spec, 0).position).norm(), 1e-6);
      EXPECT_LT(ref.linear_velocity.norm(), 1e-4);
    }
  }
}

TEST(TaskTrajectory, IsPeriodic) {
  std::mt19937 rng(35);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const TaskSpec spec = random_spec(rng, 5, true);
  const TaskTrajectory trajectory(spec);
  const double period = trajectory.cycle_duration();
  for (int k = 0; k < 200; ++k) {
    const double t = unit(rng) * period;
    const TaskReference a = trajectory.sample(t);
    const TaskReference b = trajectory.sample(t + 3.0 * period);
    EXPECT_LT((a.pose.position - b.pose.position).norm(), 1e-6);
    EXPECT_LT((a.linear_velocity - b.linear_velocity).norm(), 1e-5);
  }
}

TEST(TaskTrajectory, VelocityIsTheDerivativeOfThePoseEverywhere) {
  std::mt19937 rng(36);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const TaskSpec spec = random_spec(rng, 2 + trial % 6, trial % 3 != 0);
    const TaskTrajectory trajectory(spec);
    const double h = 1e-6;
    for (int k = 0; k < 200; ++k) {
      const double t = h + unit(rng) * 1.5 * trajectory.cycle_duration();
      const TaskReference ref = trajectory.sample(t);
      const TaskReference before = trajectory.sample(t - h);
      const TaskReference after = trajectory.sample(t + h);
      const Vector3 v = (after.pose.position - before.pose.position) / (2.0 * h);
      const Vector3 w = orientation_error(after.pose.orientation, before.pose.orientation) / (2.0 * h);
      EXPECT_LT((v - ref.linear_velocity).norm(), 1e-5) << "t " << t;
      EXPECT_LT((w - ref.angular_velocity).norm(), 1e-5) << "t " << t;
    }
  }
}

TEST(TaskTrajectory, LimitsHoldAlongTheWholeCycle) {
  std::mt19937 rng(37);
  const TaskSpec spec = random_spec(rng, 6, true);
  const TaskTrajectory trajectory(spec);
  const double dt = 1e-3;
  TaskReference previous = trajectory.sample(0.0);
  for (int k = 1; k * dt <= trajectory.cycle_duration() * 1.2; ++k) {
    const TaskReference ref = trajectory.sample(k * dt);
    EXPECT_LE(ref.linear_velocity.norm(), spec.limits.linear_speed * (1.0 + 1e-9));
    EXPECT_LE(ref.angular_velocity.norm(), spec.limits.angular_speed * (1.0 + 1e-9));
    EXPECT_LE((ref.linear_velocity - previous.linear_velocity).norm() / dt,
              spec.limits.linear_accel * (1.0 + 1e-6));
    EXPECT_LE((ref.angular_velocity - previous.angular_velocity).norm() / dt,
              spec.limits.angular_accel * (1.0 + 1e-6));
    previous = ref;
  }
}

TEST(TaskTrajectory, NegativeNanAndDefaultAreSafe) {
  std::mt19937 rng(38);
  const TaskSpec spec = random_spec(rng, 3, true);
  const TaskTrajectory trajectory(spec);
  expect_at_rest_at(trajectory.sample(-5.0), pose_of(spec, 0));
  expect_at_rest_at(trajectory.sample(std::nan("")), pose_of(spec, 0));
  const TaskTrajectory empty;
  const TaskReference ref = empty.sample(1.0);
  EXPECT_TRUE(ref.pose.position.allFinite());
  EXPECT_EQ(ref.linear_velocity, Vector3::Zero());
}

TEST(TaskTrajectory, IdenticalWaypointsWithoutDwellDoNotDivideByZero) {
  TaskSpec spec;
  spec.kind = TaskKind::kWaypoints;
  spec.count = 3;
  for (int i = 0; i < 3; ++i) {
    spec.waypoints[static_cast<std::size_t>(i)].pose.position = Vector3(0.5, 0.0, 0.4);
  }
  const TaskTrajectory trajectory(spec);
  EXPECT_EQ(trajectory.cycle_duration(), 0.0);
  expect_at_rest_at(trajectory.sample(3.0), pose_of(spec, 0));
}

TEST(TaskTrajectory, NormalisesNearlyUnitOrientations) {
  TaskSpec spec;
  spec.count = 1;
  spec.waypoints[0].pose.orientation.coeffs() *= 1.0 + 1e-8;
  const TaskTrajectory trajectory(spec);
  EXPECT_NEAR(trajectory.sample(0.0).pose.orientation.norm(), 1.0, 1e-15);
}

TEST(TaskTrajectory, RejectsInvalidSpecsWithAClearMessage) {
  std::mt19937 rng(39);
  const TaskSpec valid = random_spec(rng, 3, true);
  EXPECT_NO_THROW(TaskTrajectory{valid});

  struct Case {
    const char* name;
    void (*spoil)(TaskSpec&);
    const char* expected;  // part of the message
  };
  const Case cases[] = {
      {"no waypoints", [](TaskSpec& s) { s.count = 0; }, "waypoints"},
      {"too many", [](TaskSpec& s) { s.count = kMaxWaypoints + 1; }, "waypoints"},
      {"fixed pose with 3", [](TaskSpec& s) { s.kind = TaskKind::kFixedPose; }, "fixed pose"},
      {"linear path with 3", [](TaskSpec& s) { s.kind = TaskKind::kLinearPath; }, "linear path"},
      {"bad kind", [](TaskSpec& s) { s.kind = static_cast<TaskKind>(7); }, "kind"},
      {"non-unit quaternion", [](TaskSpec& s) { s.waypoints[1].pose.orientation.coeffs() *= 1.1; },
       "waypoint 1: orientation"},
      {"zero quaternion", [](TaskSpec& s) { s.waypoints[2].pose.orientation.coeffs().setZero(); },
       "waypoint 2: orientation"},
      {"nan position", [](TaskSpec& s) { s.waypoints[0].pose.position.x() = std::nan(""); },
       "waypoint 0: position"},
      {"inf position", [](TaskSpec& s) { s.waypoints[2].pose.position.z() = INFINITY; },
       "waypoint 2: position"},
      {"negative dwell", [](TaskSpec& s) { s.waypoints[1].dwell_s = -0.1; }, "waypoint 1: dwell"},
      {"nan dwell", [](TaskSpec& s) { s.waypoints[1].dwell_s = std::nan(""); }, "waypoint 1: dwell"},
      {"zero speed", [](TaskSpec& s) { s.limits.linear_speed = 0.0; }, "linear_speed"},
      {"negative accel", [](TaskSpec& s) { s.limits.linear_accel = -1.0; }, "linear_accel"},
      {"nan angular speed", [](TaskSpec& s) { s.limits.angular_speed = std::nan(""); }, "angular_speed"},
      {"infinite angular accel", [](TaskSpec& s) { s.limits.angular_accel = INFINITY; }, "angular_accel"},
  };
  for (const Case& c : cases) {
    TaskSpec spec = valid;
    c.spoil(spec);
    const std::string message = invalid_argument_message(spec);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.name << ": \"" << message << "\"";
  }
}

}  // namespace
}  // namespace cellguard::control
