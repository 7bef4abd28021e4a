// Datagram rules: source, session, sequence with wrap-around, non-finite values, K bad in a row.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "link_harness.hpp"

namespace cellguard::orca::test {
namespace {

TEST(OrcaRx, SteadyStateAnswersEveryState) {
  LinkHarness h;
  h.hello();
  for (int i = 0; i < 50; ++i) {
    const std::int32_t seq = h.seq;
    ASSERT_EQ(h.cycle(), CommandOutcome::hold);
    EXPECT_EQ(h.command.echo_state_seq, seq);
    EXPECT_EQ(h.command.session_id, kSession);
    EXPECT_EQ(h.command.seq, i + 1);
    EXPECT_EQ(h.last_tick.action, TickAction::fresh);
  }
  EXPECT_EQ(h.link.counters().states_accepted, 50U);
  EXPECT_EQ(h.link.counters().commands, 50U);
  EXPECT_EQ(h.link.counters().missed_periods, 0U);
}

TEST(OrcaRx, OneCommandPerState) {
  LinkHarness h;
  h.hello();
  ASSERT_EQ(h.link.on_robot_state(kController, h.next_state(), h.now_us), RxVerdict::state_accepted);
  JointCommand c;
  EXPECT_EQ(h.link.make_command({}, h.now_us, c), CommandOutcome::hold);
  EXPECT_EQ(h.link.make_command({}, h.now_us, c), CommandOutcome::no_state);
}

TEST(OrcaRx, WrongSourceIsDroppedAndCountedOnly) {
  LinkHarness h;
  h.hello();
  Session reply;
  EXPECT_EQ(h.link.on_session(kStranger, make_hello(9), h.now_us, reply), RxVerdict::dropped_wrong_source);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(h.link.on_robot_state(kStranger, h.next_state(), h.now_us), RxVerdict::dropped_wrong_source);
    EXPECT_EQ(h.link.on_malformed(kStranger), RxVerdict::dropped_wrong_source);
  }
  EXPECT_EQ(h.link.counters().wrong_source, 21U);
  // A stranger cannot fault the link or take over the session.
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_EQ(h.link.session_id(), kSession);
}

TEST(OrcaRx, ConfiguredPortIsEnforced) {
  LinkConfig config = test_config();
  config.controller_port = kController.port;
  LinkHarness h(config);
  Session reply;
  EXPECT_EQ(h.link.on_session(Endpoint{kController.address, 1}, make_hello(1), h.now_us, reply),
            RxVerdict::dropped_wrong_source);
  EXPECT_EQ(h.link.on_session(kController, make_hello(1), h.now_us, reply), RxVerdict::session_accepted);
}

TEST(OrcaRx, WrongSessionIsDroppedAndCounted) {
  LinkHarness h;
  h.hello();
  RobotState other = h.next_state();
  other.session_id = kSession + 1;
  EXPECT_EQ(h.link.on_robot_state(kController, other, h.now_us), RxVerdict::dropped_wrong_session);
  EXPECT_EQ(h.link.counters().wrong_session, 1U);
  EXPECT_FALSE(h.link.has_state());
}

TEST(OrcaRx, StatesBeforeAnySessionAreDroppedWithoutFault) {
  LinkHarness h;
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(h.link.on_robot_state(kController, h.next_state(), h.now_us), RxVerdict::dropped_wrong_session);
  }
  EXPECT_EQ(h.link.state(), LinkState::idle);
  EXPECT_EQ(h.link.counters().wrong_session, 10U);
}

TEST(OrcaRx, DuplicateAndOlderStatesAreDropped) {
  LinkHarness h;
  h.hello();
  RobotState s = h.next_state();
  s.seq = 10;
  EXPECT_EQ(h.link.on_robot_state(kController, s, h.now_us), RxVerdict::state_accepted);
  EXPECT_EQ(h.link.on_robot_state(kController, s, h.now_us), RxVerdict::dropped_stale);
  s.seq = 12;
  EXPECT_EQ(h.link.on_robot_state(kController, s, h.now_us), RxVerdict::state_accepted);  // 11 lost
  s.seq = 11;
  EXPECT_EQ(h.link.on_robot_state(kController, s, h.now_us), RxVerdict::dropped_stale);  // reordered
  EXPECT_EQ(h.link.counters().stale, 2U);
  EXPECT_EQ(h.link.latest_state().seq, 12);
  EXPECT_EQ(h.link.state(), LinkState::monitoring);  // not bad datagrams
}

TEST(OrcaRx, SequenceWrapsAtInt32Max) {
  LinkHarness h;
  h.hello();
  h.seq = std::numeric_limits<std::int32_t>::max() - 2;
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(h.cycle(), CommandOutcome::hold) << "cycle " << i;
  }
  EXPECT_EQ(h.link.latest_state().seq, std::numeric_limits<std::int32_t>::min() + 2);
  RobotState old = h.next_state();
  old.seq = std::numeric_limits<std::int32_t>::max();
  EXPECT_EQ(h.link.on_robot_state(kController, old, h.now_us), RxVerdict::dropped_stale);
  EXPECT_EQ(h.link.counters().stale, 1U);
}

TEST(OrcaRx, NonFiniteStateIsDropped) {
  LinkHarness h;
  h.hello();
  h.cycles(2);
  RobotState s = h.next_state();
  s.q[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(h.link.on_robot_state(kController, s, h.now_us), RxVerdict::dropped_not_finite);
  s.q[3] = 0.0;
  s.qd[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(h.link.on_robot_state(kController, s, h.now_us), RxVerdict::dropped_not_finite);
  EXPECT_EQ(h.link.counters().not_finite, 2U);
  EXPECT_TRUE(std::isfinite(h.link.latest_state().q[3]));
}

TEST(OrcaRx, KBadInARowIsAFault) {
  LinkHarness h;
  h.hello();
  h.cycles(2);
  EXPECT_EQ(h.link.on_malformed(kController), RxVerdict::dropped_malformed);
  RobotState nan_state = h.next_state();
  nan_state.tau[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(h.link.on_robot_state(kController, nan_state, h.now_us), RxVerdict::dropped_not_finite);
  EXPECT_EQ(h.link.on_definitions(kController), RxVerdict::definitions);  // does not reset the run
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_EQ(h.link.on_malformed(kController), RxVerdict::dropped_malformed);
  EXPECT_EQ(h.link.state(), LinkState::fault);
  EXPECT_EQ(h.link.fault(), LinkFault::bad_datagrams);
  EXPECT_EQ(h.link.counters().bad_faults, 1U);
  // In fault, states are still answered, with hold only.
  EXPECT_EQ(h.cycle(), CommandOutcome::hold);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::not_monitoring);
}

TEST(OrcaRx, AGoodStateResetsTheBadRun) {
  LinkHarness h;
  h.hello();
  for (int round = 0; round < 5; ++round) {
    h.link.on_malformed(kController);
    h.link.on_malformed(kController);
    h.cycle();
  }
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_EQ(h.link.counters().malformed, 10U);
}

TEST(OrcaRx, KIsConfigurable) {
  LinkConfig config = test_config();
  config.max_bad_in_a_row = 1;
  LinkHarness h(config);
  h.hello();
  h.link.on_malformed(kController);
  EXPECT_EQ(h.link.state(), LinkState::fault);
}

TEST(OrcaRx, ControllerStatusEndsCommanding) {
  LinkHarness h;
  h.start_commanding();
  ASSERT_EQ(h.link.state(), LinkState::commanding);
  h.status |= status_mask(StatusBit::emergency_stop);
  EXPECT_EQ(h.cycle(), CommandOutcome::hold);
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_EQ(h.link.counters().status_drops, 1U);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::status_not_ready);
}

}  // namespace
}  // namespace cellguard::orca::test
