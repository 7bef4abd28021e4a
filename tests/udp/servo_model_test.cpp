// The simulated controller's servo: delay, first-order lag, speed limits, brakes.

#include <gtest/gtest.h>

#include <cmath>

#include "tools/sim_controller/servo_model.hpp"

namespace cellguard::sim {
namespace {

TEST(ServoModel, Irb140LimitsInRadians) {
  const orca::JointVector v = irb140_speed_limits();
  EXPECT_NEAR(v[0], 200 * M_PI / 180, 1e-12);
  EXPECT_NEAR(v[3], 360 * M_PI / 180, 1e-12);
  EXPECT_NEAR(v[5], 450 * M_PI / 180, 1e-12);
}

TEST(ServoModel, ActsOnAReferenceAfterTheDelay) {
  ServoParameters p;
  p.delay_cycles = 3;
  ServoModel servo(p, {});
  orca::JointVector target{};
  target[0] = 0.001;
  for (int i = 0; i < 3; ++i) {
    servo.step(target);
    EXPECT_EQ(servo.q()[0], 0.0) << "cycle " << i;
  }
  servo.step(target);
  EXPECT_GT(servo.q()[0], 0.0);
}

TEST(ServoModel, FollowsWithAFirstOrderLag) {
  ServoParameters p;
  p.delay_cycles = 0;
  ServoModel servo(p, {});
  orca::JointVector target{};
  target[2] = 0.001;  // small: the lag, not the speed limit, decides
  servo.step(target);
  EXPECT_NEAR(servo.q()[2], 0.001 * (1 - std::exp(-p.period_s / p.time_constant_s)), 1e-15);
  for (int i = 0; i < 200; ++i) servo.step(target);
  EXPECT_NEAR(servo.q()[2], 0.001, 1e-9);
}

TEST(ServoModel, NeverMovesFasterThanTheSpeedLimit) {
  ServoParameters p;
  p.delay_cycles = 0;
  ServoModel servo(p, {});
  orca::JointVector far{};
  far.fill(3.0);
  servo.step(far);
  for (std::size_t i = 0; i < orca::kJoints; ++i) {
    EXPECT_NEAR(servo.qd()[i], p.max_speed[i], 1e-9) << "joint " << i;
  }
}

TEST(ServoModel, StopHoldsWhereTheRobotIs) {
  ServoParameters p;
  ServoModel servo(p, {});
  orca::JointVector far{};
  far.fill(1.0);
  for (int i = 0; i < 10; ++i) servo.step(far);
  servo.stop();
  const orca::JointVector here = servo.q();
  servo.step(here);
  EXPECT_EQ(servo.q(), here);
  EXPECT_EQ(servo.qd(), orca::JointVector{});
}

TEST(ServoModel, RejectsADelayBeyondItsLine) {
  ServoParameters p;
  p.delay_cycles = static_cast<int>(ServoModel::kMaxDelay);
  EXPECT_THROW(ServoModel(p, {}), std::invalid_argument);
}

}  // namespace
}  // namespace cellguard::sim
