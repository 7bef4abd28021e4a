// Missing states: hold for 1-2 periods, controlled stop and fault at the limit, new session re-arms.

#include <gtest/gtest.h>

#include "link_harness.hpp"

namespace cellguard::orca::test {
namespace {

TEST(OrcaTiming, ShortGapsAreHeld) {
  LinkHarness h;
  h.start_commanding();
  EXPECT_EQ(h.silent_cycle().action, TickAction::hold);
  EXPECT_EQ(h.last_tick.missing_periods, 1);
  EXPECT_EQ(h.silent_cycle().action, TickAction::hold);
  EXPECT_EQ(h.last_tick.missing_periods, 2);
  EXPECT_EQ(h.link.state(), LinkState::commanding);
  h.cycle();
  EXPECT_EQ(h.last_tick.action, TickAction::fresh);
  EXPECT_EQ(h.link.counters().missed_periods, 2U);
}

TEST(OrcaTiming, TimeoutStopsWithinTheLimit) {
  LinkHarness h;
  h.start_commanding();
  const std::int64_t last_state_us = h.now_us - kPeriodUs;
  const std::int64_t limit_us = 5 * kPeriodUs;
  int cycles = 0;
  while (h.silent_cycle().action == TickAction::hold) ++cycles;
  EXPECT_EQ(h.last_tick.action, TickAction::controlled_stop);
  EXPECT_EQ(cycles, 4);  // held 4 periods, stopped at the 5th
  // The tick that stopped ran at (now - period + compute): no later than the limit after the last state.
  EXPECT_LE(h.now_us - kPeriodUs - last_state_us, limit_us);
  EXPECT_EQ(h.link.state(), LinkState::fault);
  EXPECT_EQ(h.link.fault(), LinkFault::comm_timeout);
  EXPECT_EQ(h.link.counters().timeouts, 1U);
  EXPECT_EQ(h.silent_cycle().action, TickAction::controlled_stop);
}

TEST(OrcaTiming, StopIsDecidedAtTheLimitNotAfterIt) {
  LinkHarness h;
  h.hello();
  ASSERT_EQ(h.link.on_robot_state(kController, h.next_state(), h.now_us), RxVerdict::state_accepted);
  const std::int64_t t0 = h.now_us;
  EXPECT_EQ(h.link.tick(t0).action, TickAction::fresh);
  for (int k = 1; k < 5; ++k) ASSERT_EQ(h.link.tick(t0 + k * kPeriodUs).action, TickAction::hold) << k;
  EXPECT_EQ(h.link.tick(t0 + 5 * kPeriodUs).action, TickAction::controlled_stop);
}

TEST(OrcaTiming, TimeoutLimitIsConfigurable) {
  LinkConfig config = test_config();
  config.timeout_periods = 10;
  LinkHarness h(config);
  h.hello();
  h.cycle();
  for (int i = 0; i < 9; ++i) ASSERT_EQ(h.silent_cycle().action, TickAction::hold) << i;
  EXPECT_EQ(h.silent_cycle().action, TickAction::controlled_stop);
}

TEST(OrcaTiming, TimeoutRunsFromTheHelloWhenNoStateComes) {
  LinkHarness h;
  h.hello();
  h.now_us += kPeriodUs;  // first tick one period after the hello
  for (int i = 0; i < 4; ++i) ASSERT_EQ(h.silent_cycle().action, TickAction::hold);
  EXPECT_EQ(h.silent_cycle().action, TickAction::controlled_stop);
}

TEST(OrcaTiming, NewSessionReArmsAfterTimeout) {
  LinkHarness h;
  h.start_commanding();
  for (int i = 0; i < 5; ++i) h.silent_cycle();
  ASSERT_EQ(h.link.fault(), LinkFault::comm_timeout);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::not_monitoring);

  h.measured = {0.5, 0.4, 0.3, 0.2, 0.1, 0.0};
  h.hello(kSession + 7);
  h.seq = 1;
  h.cycles(100);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::started);
  EXPECT_EQ(h.cycle(JointTarget{{1, 1, 1, 1, 1, 1}, {}}), CommandOutcome::bumpless);
  EXPECT_EQ(h.command.q_ref, h.measured);
}

TEST(OrcaTiming, DefinitionsAreDueAtSessionStartAndEverySecond) {
  LinkHarness h;
  h.hello();
  EXPECT_TRUE(h.link.definitions_due(h.now_us));
  h.link.mark_definitions_sent(h.now_us);
  const std::int64_t sent = h.now_us;
  h.cycles(249);
  EXPECT_FALSE(h.link.definitions_due(h.now_us));
  h.cycles(1);
  EXPECT_TRUE(h.link.definitions_due(sent + 1'000'000));
  h.link.mark_definitions_sent(h.now_us);
  h.hello(kSession + 1);
  EXPECT_TRUE(h.link.definitions_due(h.now_us));
}

}  // namespace
}  // namespace cellguard::orca::test
