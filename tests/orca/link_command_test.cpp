// Commands: the gate, bumpless start, speed limits, invalid targets.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>

#include "drivers/orca/speed_limit.hpp"
#include "link_harness.hpp"

namespace cellguard::orca::test {
namespace {

constexpr double kPeriodS = 0.004;

TEST(OrcaCommand, MonitoringAnswersWithHoldAtTheMeasuredPosition) {
  LinkHarness h;
  h.hello();
  EXPECT_EQ(h.cycle(JointTarget{{1, 1, 1, 1, 1, 1}, {}}), CommandOutcome::hold);
  EXPECT_EQ(h.command.mode, static_cast<int>(CommandMode::hold));
  EXPECT_EQ(h.command.q_ref, h.measured);
  EXPECT_EQ(h.command.qd_ref, JointVector{});
}

TEST(OrcaCommand, CommandingNeedsGoodQuality) {
  LinkHarness h;
  h.hello();
  h.cycles(99);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::quality_too_low);  // window not full yet
  h.cycles(1);
  EXPECT_GE(h.link.quality().grade, LinkGrade::good);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::started);
  EXPECT_EQ(h.link.state(), LinkState::commanding);
}

TEST(OrcaCommand, CommandingRefusedOnFairLink) {
  LinkHarness h;
  h.hello();
  for (int i = 0; i < 100; ++i) {
    if (i % 10 == 0) {
      h.silent_cycle();  // 90 % success: fair
    } else {
      h.cycle();
    }
  }
  EXPECT_EQ(h.link.quality().grade, LinkGrade::fair);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::quality_too_low);
}

TEST(OrcaCommand, CommandingNeedsAReadyController) {
  LinkHarness h;
  h.status = status_mask(StatusBit::motors_on);  // external control not active
  h.hello();
  h.cycles(100);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::status_not_ready);
  EXPECT_EQ(LinkHarness().link.start_commanding(), CommandingOutcome::not_monitoring);
}

TEST(OrcaCommand, FirstCommandIsBumpless) {
  LinkHarness h;
  h.start_commanding();
  const JointTarget far{{2, 2, 2, 2, 2, 2}, {1, 1, 1, 1, 1, 1}};
  EXPECT_EQ(h.cycle(far), CommandOutcome::bumpless);
  EXPECT_EQ(h.command.mode, static_cast<int>(CommandMode::position_velocity));
  EXPECT_EQ(h.command.q_ref, h.measured);
  EXPECT_EQ(h.command.qd_ref, JointVector{});
  // Again after leaving and re-entering commanding, from wherever the robot is now.
  h.link.stop_commanding();
  h.measured[0] = -1.0;
  h.cycle();
  ASSERT_EQ(h.link.start_commanding(), CommandingOutcome::started);
  EXPECT_EQ(h.cycle(far), CommandOutcome::bumpless);
  EXPECT_EQ(h.command.q_ref, h.measured);
}

TEST(OrcaCommand, SmallStepsPassUnchanged) {
  LinkHarness h;
  h.start_commanding();
  h.cycle();
  JointTarget t{h.measured, {0.1, 0, 0, 0, 0, -0.1}};
  t.q[0] += 0.001;  // 0.25 rad/s
  EXPECT_EQ(h.cycle(t), CommandOutcome::as_requested);
  EXPECT_EQ(h.command.q_ref, t.q);
  EXPECT_EQ(h.command.qd_ref, t.qd);
}

TEST(OrcaCommand, LargeStepsAreShortenedToTheSpeedLimits) {
  LinkHarness h;
  h.start_commanding();
  h.cycle();
  const JointVector limits = test_config().max_joint_speed;
  JointVector previous = h.command.q_ref;
  JointTarget t{h.measured, {10, 10, 10, 10, 10, 10}};
  t.q[0] += 1.0;   // 250 rad/s
  t.q[1] -= 0.01;  // 2.5 rad/s, but shortened with the rest
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(h.cycle(t), CommandOutcome::speed_limited);
    for (std::size_t j = 0; j < kJoints; ++j) {
      EXPECT_LE(std::abs(h.command.q_ref[j] - previous[j]), limits[j] * kPeriodS + 1e-12) << j;
      EXPECT_LE(std::abs(h.command.qd_ref[j]), limits[j]);
    }
    // Direction kept: joint 1 moves in proportion to joint 0.
    EXPECT_NEAR((h.command.q_ref[1] - previous[1]) / (h.command.q_ref[0] - previous[0]), -0.01, 1e-9);
    previous = h.command.q_ref;
  }
  EXPECT_EQ(h.link.counters().commands_limited, 20U);
}

TEST(OrcaCommand, NonFiniteTargetRepeatsTheLastReference) {
  LinkHarness h;
  h.start_commanding();
  h.cycle();
  const JointVector last = h.command.q_ref;
  JointTarget t{h.measured, {}};
  t.q[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(h.cycle(t), CommandOutcome::target_invalid);
  EXPECT_EQ(h.command.q_ref, last);
  EXPECT_EQ(h.link.counters().targets_invalid, 1U);
}

TEST(OrcaSpeedLimit, ScalesTheWholeStep) {
  const JointVector from{};
  const JointVector limits{1, 1, 1, 1, 1, 1};
  JointVector out{};
  EXPECT_FALSE(limit_step(from, {0.004, -0.004, 0, 0, 0, 0}, limits, kPeriodS, out));
  EXPECT_EQ(out, (JointVector{0.004, -0.004, 0, 0, 0, 0}));
  EXPECT_TRUE(limit_step(from, {0.008, 0.002, 0, 0, 0, 0}, limits, kPeriodS, out));
  EXPECT_DOUBLE_EQ(out[0], 0.004);
  EXPECT_DOUBLE_EQ(out[1], 0.001);
}

TEST(OrcaLinkConfig, InvalidConfigurationIsRefused) {
  LinkConfig config = test_config();
  EXPECT_TRUE(validate(config).empty());
  config.max_joint_speed[4] = 0.0;
  EXPECT_FALSE(validate(config).empty());
  EXPECT_THROW(SessionRules{config}, std::invalid_argument);
  config = test_config();
  config.timeout_periods = 2;
  EXPECT_FALSE(validate(config).empty());
}

}  // namespace
}  // namespace cellguard::orca::test
