// The link against a hostile or broken network: the peer pinned at accept, sequence numbers that may not
// jump, braking steps, the controlled stop for a cause outside the link, and the operator's re-arm.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <utility>

#include "drivers/orca/speed_limit.hpp"
#include "link_harness.hpp"

namespace cellguard::orca::test {
namespace {

constexpr Endpoint kOtherPort{kController.address, 40000};

TEST(OrcaHardening, WhileTheSessionLivesAnotherPortIsAStranger) {
  LinkHarness h;
  h.start_commanding();
  ASSERT_EQ(h.cycle(), CommandOutcome::bumpless);
  Session reply;
  EXPECT_EQ(h.link.on_session(kOtherPort, make_hello(kSession), h.now_us, reply),
            RxVerdict::dropped_wrong_source);
  Session bad_period = make_hello(7);
  bad_period.period_us = 1234;
  EXPECT_EQ(h.link.on_session(kOtherPort, bad_period, h.now_us, reply), RxVerdict::dropped_wrong_source);
  Session bye = make_hello(kSession);
  bye.kind = static_cast<std::int32_t>(SessionKind::bye);
  EXPECT_EQ(h.link.on_session(kOtherPort, bye, h.now_us, reply), RxVerdict::dropped_wrong_source);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(h.link.on_malformed(kOtherPort), RxVerdict::dropped_wrong_source);
  EXPECT_FALSE(h.link.may_decode(kOtherPort));
  EXPECT_EQ(h.link.on_robot_state(kOtherPort, h.next_state(), h.now_us), RxVerdict::dropped_wrong_source);

  EXPECT_EQ(h.link.state(), LinkState::commanding);
  EXPECT_EQ(h.link.peer(), kController);
  EXPECT_EQ(h.link.reply_to(), kController);
  EXPECT_EQ(h.link.counters().bad_faults, 0u);
  EXPECT_EQ(h.cycle(JointTarget{h.measured, {}}), CommandOutcome::as_requested);
}

TEST(OrcaHardening, AfterATimeoutANewPortMayStartASession) {
  LinkHarness h;
  h.start_commanding();
  for (int i = 0; i < 5; ++i) h.silent_cycle();
  ASSERT_EQ(h.link.fault(), LinkFault::comm_timeout);
  EXPECT_TRUE(h.link.may_decode(kOtherPort));
  Session reply;
  EXPECT_EQ(h.link.on_session(kOtherPort, make_hello(kSession), h.now_us, reply),
            RxVerdict::session_accepted);
  EXPECT_EQ(h.link.peer(), kOtherPort);
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_EQ(h.link.fault(), LinkFault::none);
}

// The link thread connects its socket to the peer while peer_pinned(): that must hold exactly while a
// stranger's hello is dropped, else the kernel would filter what the link would read, or let through what
// the link drops anyway.
TEST(OrcaHardening, ThePeerIsPinnedExactlyWhileAnotherPortIsNotRead) {
  LinkHarness h;
  const auto pinned_to_controller = [&] {
    EXPECT_EQ(h.link.may_decode(kOtherPort), !h.link.peer_pinned());
    return h.link.peer_pinned() && h.link.peer() == kController;
  };
  EXPECT_FALSE(pinned_to_controller()) << "idle";
  h.start_commanding();
  EXPECT_TRUE(pinned_to_controller()) << "commanding";
  for (int i = 0; i < 5; ++i) h.silent_cycle();
  ASSERT_EQ(h.link.fault(), LinkFault::comm_timeout);
  EXPECT_FALSE(pinned_to_controller()) << "timed out";
  h.cycle();
  EXPECT_FALSE(pinned_to_controller()) << "states back, fault still latched";
  ASSERT_EQ(h.link.rearm(h.now_us), RearmOutcome::rearmed);
  EXPECT_TRUE(pinned_to_controller()) << "re-armed";
  for (int i = 0; i < 3; ++i) (void)h.link.on_malformed(kController);
  EXPECT_TRUE(pinned_to_controller()) << "bad datagrams: a fault of the same session";
  Session bye = make_hello(kSession);
  bye.kind = static_cast<std::int32_t>(SessionKind::bye);
  ASSERT_EQ(h.link.on_session(kController, bye, h.now_us, h.reply), RxVerdict::session_ended);
  EXPECT_FALSE(pinned_to_controller()) << "after the bye";
  ASSERT_EQ(h.hello(), RxVerdict::session_accepted);
  EXPECT_TRUE(pinned_to_controller()) << "a new hello";
  Session bad_period = make_hello(kSession + 1);
  bad_period.period_us = 1234;
  ASSERT_EQ(h.link.on_session(kController, bad_period, h.now_us, h.reply), RxVerdict::session_rejected);
  EXPECT_FALSE(pinned_to_controller()) << "a rejected hello of the peer ends its session";
}

TEST(OrcaHardening, ASequenceNumberMayRunAheadOnlyAsFarAsTheClockExplains) {
  LinkHarness h;
  h.start_commanding();
  ASSERT_EQ(h.cycle(), CommandOutcome::bumpless);
  RobotState far = h.next_state();
  far.seq = h.seq + 1'000'000;
  EXPECT_EQ(h.link.on_robot_state(kController, far, h.now_us), RxVerdict::dropped_seq_jump);
  EXPECT_EQ(h.link.counters().seq_jumps, 1u);
  // The honest states after it are not stale.
  EXPECT_EQ(h.cycle(JointTarget{h.measured, {}}), CommandOutcome::as_requested);
  // A silence of 50 periods (the controller kept counting) then a state 50 ahead: accepted.
  h.seq += 50;
  h.now_us += 50 * kPeriodUs;
  EXPECT_EQ(h.link.on_robot_state(kController, h.next_state(), h.now_us), RxVerdict::state_accepted);
}

TEST(OrcaHardening, BrakeStepDeceleratesWithinTheLimitsAlongThePath) {
  const JointVector a{10.0, 10.0, 10.0, 20.0, 20.0, 20.0};
  JointVector q{}, qd{0.3, -0.15, 0.0, 0.0, 0.0, 0.0};
  int steps = 0;
  while (qd[0] > 0.0 && steps < 100) {
    JointVector q_next{}, qd_next{};
    brake_step(q, qd, a, 0.004, q_next, qd_next);
    for (std::size_t i = 0; i < kJoints; ++i) {
      EXPECT_LE(std::abs(qd_next[i] - qd[i]), a[i] * 0.004 + 1e-12);
      EXPECT_NEAR(q_next[i] - q[i], 0.5 * (qd[i] + qd_next[i]) * 0.004, 1e-15);
    }
    EXPECT_NEAR(qd_next[1], -0.5 * qd_next[0], 1e-12) << "the direction in joint space is kept";
    q = q_next;
    qd = qd_next;
    ++steps;
  }
  EXPECT_EQ(qd[0], 0.0);
  EXPECT_LE(steps, 9);
  // Stopping distance of a constant deceleration: v^2 / (2 a) = 4.5 mm (+ half a step of rounding).
  EXPECT_NEAR(q[0], 0.3 * 0.3 / 20.0, 0.3 * 0.004);
}

TEST(OrcaHardening, FaultStopKeepsCommandingTheBrakingReference) {
  LinkHarness h;
  h.start_commanding();
  h.cycle(JointTarget{h.measured, {}});
  h.link.fault_stop(LinkFault::answers_late);
  EXPECT_EQ(h.link.state(), LinkState::fault);
  JointVector q = h.measured;
  q[0] += 0.001;
  ASSERT_EQ(h.link.on_robot_state(kController, h.next_state(), h.now_us), RxVerdict::state_accepted);
  EXPECT_EQ(h.link.make_command(JointTarget{q, {0.1, 0, 0, 0, 0, 0}}, h.now_us, h.command),
            CommandOutcome::as_requested);
  EXPECT_EQ(h.command.mode, static_cast<std::int32_t>(CommandMode::position_velocity));
  EXPECT_EQ(h.command.q_ref, q);
  EXPECT_EQ(h.link.start_commanding(), CommandingOutcome::not_monitoring);
}

TEST(OrcaHardening, RearmClearsAFaultOnlyOnceItsCauseHasGone) {
  LinkHarness h;
  EXPECT_EQ(h.link.rearm(h.now_us), RearmOutcome::not_in_fault);
  h.start_commanding();
  for (int i = 0; i < 5; ++i) h.silent_cycle();
  ASSERT_EQ(h.link.fault(), LinkFault::comm_timeout);
  EXPECT_EQ(h.link.rearm(h.now_us), RearmOutcome::states_missing);
  h.cycle();
  EXPECT_EQ(h.link.state(), LinkState::fault) << "a fresh state alone must not clear the fault";
  EXPECT_EQ(h.link.rearm(h.now_us), RearmOutcome::rearmed);
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_EQ(h.link.session_id(), kSession);
  EXPECT_EQ(h.link.counters().rearms, 1u);

  // Bad datagrams: refused while the latest one was bad.
  h.cycles(100);
  ASSERT_EQ(h.link.start_commanding(), CommandingOutcome::started);
  for (int i = 0; i < 3; ++i) h.link.on_malformed(kController);
  ASSERT_EQ(h.link.fault(), LinkFault::bad_datagrams);
  h.cycle();
  h.link.on_malformed(kController);
  EXPECT_EQ(h.link.rearm(h.now_us), RearmOutcome::bad_datagrams);
  h.cycle();
  EXPECT_EQ(h.link.rearm(h.now_us), RearmOutcome::rearmed);
}

// The daemon test ResetRearmsTheLinkAfterACommTimeoutOnlyOnceTheControllerIsBack once saw, in CI, an
// accepted reset followed by "comm timeout" again and no commanding within 3 s. Its sequence, driven here
// by a clock of the test's own: a 1 s silence (comm timeout), the same session's states back, then the
// reset at every phase within a period, before and after the state of that period. As long as the states
// keep coming the re-armed link commands within the quality window; only a gap of the comm timeout after
// the re-arm (the controller's states stopped again: on the test host, its thread or the loopback) gives
// the fault again, latched until the next reset, as in CI.
TEST(OrcaHardening, ARearmedLinkCommandsAgainUnlessTheStatesStopOnceMore) {
  constexpr int kSilentCycles = 250;  // 1 s
  constexpr int kBackCycles = 75;     // 0.3 s of states before the reset
  const auto run = [](std::int64_t reset_phase_us, int gap_after_reset) {
    LinkHarness h;
    h.start_commanding();
    EXPECT_EQ(h.link.state(), LinkState::commanding);
    for (int i = 0; i < kSilentCycles; ++i) h.silent_cycle();
    EXPECT_EQ(h.link.fault(), LinkFault::comm_timeout);
    h.cycles(kBackCycles);
    EXPECT_EQ(h.link.state(), LinkState::fault);
    // The reset comes `reset_phase_us` into the period after the last state (the link thread serves it at
    // its next pass: at that state's arrival or at its own deadline, whichever is first).
    EXPECT_EQ(h.link.rearm(h.now_us - kPeriodUs + reset_phase_us), RearmOutcome::rearmed);
    for (int i = 0; i < gap_after_reset; ++i) h.silent_cycle();
    int cycles_to_commanding = -1;
    for (int i = 0; i < 2 * QualityWindow::kCycles && cycles_to_commanding < 0; ++i) {
      // As the link thread does with each fresh state: start commanding when the quality allows.
      if (h.link.state() == LinkState::monitoring) (void)h.link.start_commanding();
      if (h.link.state() == LinkState::commanding) cycles_to_commanding = i;
      h.cycle();
    }
    return std::pair{cycles_to_commanding, h.link.fault()};
  };
  int slowest = 0;
  for (std::int64_t phase_us = 0; phase_us < kPeriodUs; phase_us += 250) {
    const auto [cycles, fault] = run(phase_us, 0);
    slowest = std::max(slowest, cycles);
    EXPECT_GE(cycles, 0) << "reset " << phase_us << " us into the period: not commanding";
    EXPECT_LE(cycles, QualityWindow::kCycles) << "reset " << phase_us << " us into the period";
    EXPECT_EQ(fault, LinkFault::none) << "reset " << phase_us << " us into the period";
  }
  std::cout << "re-armed: commanding after at most " << slowest << " states\n";
  // Four missing states after the reset: no fault (the timeout is five periods) ...
  EXPECT_EQ(run(0, 4).second, LinkFault::none);
  // ... five: the comm timeout again, and no commanding without another reset.
  const auto [cycles, fault] = run(0, 5);
  EXPECT_EQ(fault, LinkFault::comm_timeout);
  EXPECT_EQ(cycles, -1);
}

}  // namespace
}  // namespace cellguard::orca::test
