// The session: start and bumpless restart, gating on the controller's states, seqno, drops, timeout.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "session_harness.hpp"

namespace cellguard::egm::test {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using M = abb::egm::EgmMotorState;
using C = abb::egm::EgmMCIState;
using R = abb::egm::EgmRapidCtrlExecState;

orca::JointTarget far_target() {
  orca::JointTarget t;
  t.q = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  return t;
}

TEST(EgmSessionConfig, DefaultsAndValidation) {
  EgmConfig c;
  EXPECT_EQ(c.listen_port, 6511);
  EXPECT_EQ(c.period_us, 4000);
  EXPECT_FALSE(validate(c).empty());  // no robot address, no speed limits
  EXPECT_TRUE(validate(test_config()).empty());
  EXPECT_THROW(EgmSession{c}, std::invalid_argument);
  EgmConfig bad = test_config();
  bad.max_joint_speed[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(validate(bad).empty());
}

TEST(EgmSession, FirstPacketStartsASessionAndIsAnsweredToItsSource) {
  SessionHarness h;
  EXPECT_EQ(h.session.state(), orca::LinkState::idle);
  h.next_seqno = 17;  // not 0: the first packet starts a session anyway
  EXPECT_EQ(h.receive({}), EgmRxVerdict::session_started);
  EXPECT_EQ(h.session.reply_to(), kRobot);
  const EgmReply r = h.session.make_reply({}, h.now_us, h.buffer);
  EXPECT_GT(r.size, 0U);
  EXPECT_EQ(h.receive({}), EgmRxVerdict::accepted);
  EXPECT_EQ(h.session.counters().sessions, 1U);
}

TEST(EgmSession, CommandingWaitsForAFullWindowOfFreshStates) {
  SessionHarness h;
  h.session.request_commanding(true);
  for (int i = 0; i < orca::QualityWindow::kCycles - 1; ++i) {
    EXPECT_EQ(h.cycle({}, far_target()).outcome, orca::CommandOutcome::hold) << i;
  }
  EXPECT_EQ(h.session.state(), orca::LinkState::monitoring);
  EXPECT_EQ(h.start_commanding({}, far_target()).outcome, orca::CommandOutcome::bumpless);
  EXPECT_EQ(h.session.state(), orca::LinkState::commanding);
}

TEST(EgmSession, SessionStartIsBumpless) {
  SessionHarness h;
  const EgmReply first = h.start_commanding({}, far_target());
  EXPECT_EQ(first.outcome, orca::CommandOutcome::bumpless);
  const abb::egm::EgmSensor s = h.sent(first);
  const RobotSpec spec;
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(s.planned().joints().joints(i), spec.joints_deg[static_cast<std::size_t>(i)], 1e-12);
    EXPECT_EQ(s.speedref().joints().joints(i), 0.0);
  }
  EXPECT_EQ(s.header().mtype(), abb::egm::EgmHeader::MSGTYPE_CORRECTION);
}

TEST(EgmSession, SeqnoZeroRestartsBumplessAtTheNewMeasurement) {
  SessionHarness h;
  h.start_commanding({}, far_target());
  for (int i = 0; i < 10; ++i) h.cycle({}, far_target());
  EXPECT_EQ(h.session.last_command().mode, static_cast<std::int32_t>(orca::CommandMode::position_velocity));
  h.next_seqno = 0;
  RobotSpec moved;
  moved.joints_deg = {5, 5, 5, 5, 5, 5};
  EXPECT_EQ(h.receive(moved), EgmRxVerdict::session_started);
  const EgmReply hold = h.session.make_reply(far_target(), h.now_us, h.buffer);
  EXPECT_EQ(hold.outcome, orca::CommandOutcome::hold);  // a new session is graded afresh
  EXPECT_NEAR(h.sent(hold).planned().joints().joints(0), 5.0, 1e-12);
  EXPECT_EQ(h.session.counters().sessions, 2U);
  h.now_us += kPeriodUs;
  const EgmReply r = h.start_commanding(moved, far_target());
  EXPECT_EQ(r.outcome, orca::CommandOutcome::bumpless);
  EXPECT_NEAR(h.sent(r).planned().joints().joints(0), 5.0, 1e-12);
}

TEST(EgmSession, CommandsFollowTheTargetWithinSpeedLimits) {
  SessionHarness h;
  h.start_commanding({}, far_target());  // bumpless
  const double start = 10.0 * kDeg;
  const EgmReply r = h.cycle({}, far_target());
  EXPECT_EQ(r.outcome, orca::CommandOutcome::speed_limited);
  // Joint 0 moves at most 3 rad/s * 4 ms; the whole step is scaled by one factor.
  const double q0 = h.session.last_command().q_ref[0];
  EXPECT_LE(q0 - start, 3.0 * 0.004 + 1e-12);
  EXPECT_GT(q0, start);
  EXPECT_NEAR(h.sent(r).planned().joints().joints(0), q0 / kDeg, 1e-9);

  orca::JointTarget near = {h.session.last_command().q_ref, {0.1, 0, 0, 0, 0, 100.0}};
  near.q[1] += 0.001;
  const EgmReply ok = h.cycle({}, near);
  EXPECT_EQ(ok.outcome, orca::CommandOutcome::as_requested);
  const abb::egm::EgmSensor s = h.sent(ok);
  EXPECT_NEAR(s.speedref().joints().joints(0), 0.1 / kDeg, 1e-9);
  EXPECT_NEAR(s.speedref().joints().joints(5), 7.0 / kDeg, 1e-9);  // clamped to the joint's limit
  EXPECT_EQ(h.session.counters().commands_limited, 1U);
}

TEST(EgmSession, NonFiniteTargetRepeatsTheLastReference) {
  SessionHarness h;
  h.start_commanding({}, far_target());
  h.cycle({}, far_target());
  const orca::JointVector before = h.session.last_command().q_ref;
  orca::JointTarget bad = far_target();
  bad.q[2] = std::numeric_limits<double>::quiet_NaN();
  const EgmReply r = h.cycle({}, bad);
  EXPECT_EQ(r.outcome, orca::CommandOutcome::target_invalid);
  EXPECT_EQ(h.session.last_command().q_ref, before);
  // A named copy: a range-for over a member of the temporary h.sent(r) reads it after it is destroyed.
  const abb::egm::EgmSensor sent = h.sent(r);
  for (const double d : sent.planned().joints().joints()) EXPECT_TRUE(std::isfinite(d));
}

TEST(EgmSession, HoldsUnlessMotorsOnMciRunningAndRapidRunningOrUndefined) {
  struct Case {
    M::MotorStateType motor;
    C::MCIStateType mci;
    R::RapidCtrlExecStateType rapid;
    bool commands;
  };
  const Case cases[] = {
      {M::MOTORS_ON, C::MCI_RUNNING, R::RAPID_RUNNING, true},
      {M::MOTORS_ON, C::MCI_RUNNING, R::RAPID_UNDEFINED, true},
      {M::MOTORS_OFF, C::MCI_RUNNING, R::RAPID_RUNNING, false},
      {M::MOTORS_ON, C::MCI_STOPPED, R::RAPID_RUNNING, false},
      {M::MOTORS_ON, C::MCI_ERROR, R::RAPID_RUNNING, false},
      {M::MOTORS_ON, C::MCI_RUNNING, R::RAPID_STOPPED, false},
  };
  for (const Case& c : cases) {
    SessionHarness h;
    const RobotSpec spec{.motor = c.motor, .mci = c.mci, .rapid = c.rapid};
    h.start_commanding(spec, far_target());
    const EgmReply r = h.cycle(spec, far_target());
    if (c.commands) {
      EXPECT_EQ(h.session.state(), orca::LinkState::commanding);
      EXPECT_EQ(r.outcome, orca::CommandOutcome::speed_limited);
    } else {
      EXPECT_EQ(h.session.state(), orca::LinkState::monitoring);
      EXPECT_EQ(r.outcome, orca::CommandOutcome::hold);
      EXPECT_NEAR(h.sent(r).planned().joints().joints(0), 10.0, 1e-12);  // the measurement
      EXPECT_EQ(h.sent(r).speedref().joints().joints(0), 0.0);
    }
    EXPECT_GT(r.size, 0U);  // answered either way
  }
}

TEST(EgmSession, LosingThePermissionHoldsAndRegainingItIsBumpless) {
  SessionHarness h;
  h.start_commanding({}, far_target());
  for (int i = 0; i < 5; ++i) h.cycle({}, far_target());
  RobotSpec off;
  off.motor = M::MOTORS_OFF;
  off.joints_deg = {11, -20, 30, -40, 50, -60};
  EXPECT_EQ(h.cycle(off, far_target()).outcome, orca::CommandOutcome::hold);
  RobotSpec on;
  on.joints_deg = off.joints_deg;
  const EgmReply r = h.cycle(on, far_target());
  EXPECT_EQ(r.outcome, orca::CommandOutcome::bumpless);
  EXPECT_NEAR(h.sent(r).planned().joints().joints(0), 11.0, 1e-12);
}

TEST(EgmSession, WithoutARequestItOnlyHolds) {
  SessionHarness h;
  EXPECT_EQ(h.cycle({}, far_target()).outcome, orca::CommandOutcome::hold);
  EXPECT_EQ(h.cycle({}, far_target()).outcome, orca::CommandOutcome::hold);
  EXPECT_EQ(h.session.state(), orca::LinkState::monitoring);
}

TEST(EgmSession, ReplySeqnoIncrementsAndEchoesTheRobot) {
  SessionHarness h;
  std::uint32_t previous = 0;
  for (int i = 0; i < 5; ++i) {
    const EgmReply r = h.cycle({});
    const abb::egm::EgmSensor s = h.sent(r);
    if (i > 0) {
      EXPECT_EQ(s.header().seqno(), previous + 1);
    }
    previous = s.header().seqno();
    EXPECT_EQ(h.session.last_command().echo_state_seq, i);
    EXPECT_EQ(s.header().tm(), static_cast<std::uint32_t>((h.now_us - kPeriodUs + 200) / 1000));
  }
  EXPECT_EQ(h.session.counters().replies, 5U);
}

TEST(EgmSession, OneReplyPerRobotMessage) {
  SessionHarness h;
  h.receive({});
  EXPECT_GT(h.session.make_reply({}, h.now_us, h.buffer).size, 0U);
  const EgmReply again = h.session.make_reply({}, h.now_us, h.buffer);
  EXPECT_EQ(again.outcome, orca::CommandOutcome::no_state);
  EXPECT_EQ(again.size, 0U);
}

TEST(EgmSession, DropsAreCountedAndNotAnswered) {
  SessionHarness h;
  h.cycle({});
  const std::vector<std::uint8_t> good = robot_bytes({.seqno = 50});
  EXPECT_EQ(h.session.on_datagram(kStranger, good, h.now_us), EgmRxVerdict::dropped_wrong_source);
  const std::vector<std::uint8_t> garbage{0xFF, 0x00};
  EXPECT_EQ(h.session.on_datagram(kRobot, garbage, h.now_us), EgmRxVerdict::dropped_malformed);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(h.receive({.joints_deg = {nan, 0, 0, 0, 0, 0}}), EgmRxVerdict::dropped_not_finite);
  EXPECT_EQ(h.session.make_reply({}, h.now_us, h.buffer).outcome, orca::CommandOutcome::no_state);
  h.next_seqno = 0;
  h.next_seqno = 1;
  EXPECT_EQ(h.receive({}), EgmRxVerdict::accepted);  // seqno 1 > 0
  h.next_seqno = 1;
  EXPECT_EQ(h.receive({}), EgmRxVerdict::dropped_stale);  // duplicate
  const EgmCounters& c = h.session.counters();
  EXPECT_EQ(c.wrong_source, 1U);
  EXPECT_EQ(c.malformed, 1U);
  EXPECT_EQ(c.not_finite, 1U);
  EXPECT_EQ(c.stale, 1U);
  // The link's own counters (what the daemon reports) name the NaN too, not only the session's.
  EXPECT_EQ(h.session.link().counters().not_finite, 1U);
  EXPECT_EQ(h.session.link().counters().malformed, 1U);
  EXPECT_EQ(h.session.state(), orca::LinkState::monitoring);  // two bad in a row: below the limit
}

TEST(EgmSession, BadDatagramsInARowFaultUntilANewSession) {
  SessionHarness h;
  h.start_commanding();
  const std::vector<std::uint8_t> garbage{0xFF};
  for (int i = 0; i < 3; ++i) h.session.on_datagram(kRobot, garbage, h.now_us);
  EXPECT_EQ(h.session.state(), orca::LinkState::fault);
  EXPECT_EQ(h.session.fault(), orca::LinkFault::bad_datagrams);
  EXPECT_EQ(h.cycle({}, far_target()).outcome, orca::CommandOutcome::hold);  // still answered
  h.next_seqno = 0;
  EXPECT_EQ(h.receive({}), EgmRxVerdict::session_started);
  EXPECT_EQ(h.session.fault(), orca::LinkFault::none);
}

TEST(EgmSession, WrongSourceCannotFaultTheLink) {
  SessionHarness h;
  h.cycle({});
  const std::vector<std::uint8_t> garbage{0xFF};
  for (int i = 0; i < 10; ++i) h.session.on_datagram(kStranger, garbage, h.now_us);
  EXPECT_EQ(h.session.fault(), orca::LinkFault::none);
}

TEST(EgmSession, MissingMessagesHoldThenTimeOutToControlledStop) {
  SessionHarness h;
  h.start_commanding({}, far_target());
  for (int i = 0; i < 3; ++i) h.cycle({}, far_target());
  EXPECT_EQ(h.last_tick.action, orca::TickAction::fresh);
  // Ticks come 4.3, 8.3, ... ms after the last message: held 4 times, stopped at 20.3 ms (limit 20 ms).
  for (int i = 0; i < 4; ++i) EXPECT_EQ(h.silent_cycle().action, orca::TickAction::hold) << i;
  EXPECT_EQ(h.silent_cycle().action, orca::TickAction::controlled_stop);
  EXPECT_EQ(h.session.fault(), orca::LinkFault::comm_timeout);
  EXPECT_EQ(h.session.state(), orca::LinkState::fault);
  EXPECT_EQ(h.silent_cycle().action, orca::TickAction::controlled_stop);
  EXPECT_EQ(h.session.counters().timeouts, 1U);

  // The robot comes back counting on: the same session, and the fault stays until the operator re-arms.
  EXPECT_EQ(h.receive({}), EgmRxVerdict::accepted);
  EXPECT_EQ(h.session.fault(), orca::LinkFault::comm_timeout);
  EXPECT_EQ(h.session.make_reply(far_target(), h.now_us, h.buffer).outcome, orca::CommandOutcome::hold);
  EXPECT_EQ(h.session.link().rearm(h.now_us), orca::RearmOutcome::rearmed);
  h.now_us += kPeriodUs;
  EXPECT_EQ(h.start_commanding({}, far_target()).outcome, orca::CommandOutcome::bumpless);
  // A controller that starts EGM again (seqno 0) starts a new session, which leaves any fault.
  for (int i = 0; i < 6; ++i) h.silent_cycle();
  EXPECT_EQ(h.session.fault(), orca::LinkFault::comm_timeout);
  h.next_seqno = 0;
  EXPECT_EQ(h.receive({}), EgmRxVerdict::session_started);
  EXPECT_EQ(h.session.fault(), orca::LinkFault::none);
}

TEST(EgmSession, ClearFault) {
  SessionHarness h;
  EXPECT_FALSE(h.session.clear_fault(h.now_us));
  h.cycle({});
  const std::vector<std::uint8_t> garbage{0xFF};
  for (int i = 0; i < 3; ++i) h.session.on_datagram(kRobot, garbage, h.now_us);
  EXPECT_TRUE(h.session.clear_fault(h.now_us));
  EXPECT_EQ(h.session.state(), orca::LinkState::monitoring);
}

// The hardening rules of the ORCA link hold for EGM, since both run the same link rules.
TEST(EgmSession, AnotherPortOfTheRobotCannotTakeOverALiveSession) {
  SessionHarness h;  // robot_port 0: any port may start a session, but it is pinned once one lives
  h.start_commanding();
  const orca::Endpoint other{kRobot.address, static_cast<std::uint16_t>(kRobot.port + 1)};
  const std::vector<std::uint8_t> restart = robot_bytes({.seqno = 0, .joints_deg = {0, 0, 0, 0, 0, 0}});
  EXPECT_EQ(h.session.on_datagram(other, restart, h.now_us), EgmRxVerdict::dropped_wrong_source);
  EXPECT_EQ(h.session.state(), orca::LinkState::commanding);
  EXPECT_EQ(h.session.reply_to(), kRobot);
  EXPECT_EQ(h.session.counters().sessions, 1U);
  // Once the session has timed out, the other port may start one.
  for (int i = 0; i < 5; ++i) h.silent_cycle();
  EXPECT_EQ(h.session.fault(), orca::LinkFault::comm_timeout);
  EXPECT_EQ(h.session.on_datagram(other, restart, h.now_us), EgmRxVerdict::session_started);
  EXPECT_EQ(h.session.reply_to(), other);
}

TEST(EgmSession, ASeqnoFarAheadIsDroppedAndDoesNotMakeLaterOnesStale) {
  SessionHarness h;
  h.start_commanding();
  const std::uint32_t next = h.next_seqno;
  EXPECT_EQ(h.receive({.seqno = next + 100000}, true), EgmRxVerdict::dropped_seq_jump);
  EXPECT_EQ(h.receive({}), EgmRxVerdict::accepted);
  EXPECT_EQ(h.session.counters().seq_jumps, 1U);
}

TEST(EgmSession, JointSpeedsAreEstimatedFromThePositions) {
  SessionHarness h;
  // Joint 1 turns at 25 deg/s (0.1 deg per 4 ms period), joint 4 at -50 deg/s; the rest stand still.
  RobotSpec spec;
  for (int i = 0; i < 60; ++i) {
    spec.joints_deg[0] = 10.0 + 0.1 * i;
    spec.joints_deg[3] = -40.0 - 0.2 * i;
    h.cycle(spec);
  }
  const orca::JointVector& qd = h.session.latest().robot.qd;
  EXPECT_NEAR(qd[0], 25.0 * kDeg, 1e-6);
  EXPECT_NEAR(qd[3], -50.0 * kDeg, 1e-6);
  EXPECT_NEAR(qd[1], 0.0, 1e-12);
  // A lost message: the difference spans two periods, the estimate stays.
  h.next_seqno += 1;
  spec.joints_deg[0] += 0.2;
  spec.joints_deg[3] -= 0.4;
  h.cycle(spec);
  EXPECT_NEAR(h.session.latest().robot.qd[0], 25.0 * kDeg, 1e-6);
  // A new session starts at rest.
  h.next_seqno = 0;
  h.cycle(spec);
  EXPECT_EQ(h.session.latest().robot.qd[0], 0.0);
}

TEST(EgmSession, AControlledStopForALateControlStepBrakesAlongTheTarget) {
  SessionHarness h;
  h.start_commanding();
  h.cycle({});
  h.session.link().fault_stop(orca::LinkFault::answers_late);
  orca::JointTarget brake;
  brake.q = h.session.last_command().q_ref;
  brake.q[0] += 0.001;
  brake.qd[0] = 0.25;
  const EgmReply r = h.cycle({}, brake);
  EXPECT_EQ(h.session.state(), orca::LinkState::fault);
  EXPECT_EQ(r.outcome, orca::CommandOutcome::as_requested);
  EXPECT_NEAR(h.sent(r).planned().joints().joints(0), brake.q[0] / kDeg, 1e-9);
  EXPECT_NEAR(h.sent(r).speedref().joints().joints(0), 0.25 / kDeg, 1e-9);
  // The operator's re-arm, once the cause has gone, returns to monitoring.
  EXPECT_EQ(h.session.link().rearm(h.now_us), orca::RearmOutcome::rearmed);
  EXPECT_EQ(h.session.state(), orca::LinkState::monitoring);
}

TEST(EgmSession, NoTickActionBeforeTheFirstMessage) {
  SessionHarness h;
  EXPECT_EQ(h.silent_cycle().action, orca::TickAction::none);
}

}  // namespace
}  // namespace cellguard::egm::test
